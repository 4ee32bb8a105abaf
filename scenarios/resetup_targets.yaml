# yaml-language-server: $schema=../bench/schemas/scenario.schema.json
#
# Setup again between two sessions, to a support 5 cm higher (REQ-SET-001, REQ-SET-002,
# REQ-ROM-001). Proves that a SETUP from ready moves the support and the handles together: the
# support carries the patient's shoulder, so while it rises the handles must rise with it or the
# arm is compressed. The support actuator is slow (1 cm/s): a firmware that moves the handles'
# base in the approach's own second and leaves the actuator to follow at its speed takes this
# P5 woman's wrist 8.8 deg below its range of motion for 4 s (the reference before it commanded
# the setup axes along the approach's path). The second session runs in the other mode.
name: resetup_targets
description: >-
  SETUP to patient targets, a short session, SETUP again to a support 5 cm higher, a second
  session: the patient's joints stay in range while the support moves and every setup axis is
  within 1 mm of its target at ready.
patient: female_p05
steps:
  - setup: {support_height_m: 0.17, support_fore_aft_m: 0.82, bed_lift_m: 0.62}
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 40}
  - hmi: {command: start, mode: passive_sync, speed: 2.0, repetitions: 1}
  - expect: {state: running, within_ms: 100}
  - wait: {until: ready, timeout_s: 30}
  - setup: {support_height_m: 0.22, support_fore_aft_m: 0.82, bed_lift_m: 0.62}
  - hmi: {command: setup}
  - expect: {state: setup, within_ms: 100}
  - wait: {until: ready, timeout_s: 40}
  - expect: {axis: setup.support_height, position_mm: 220, tol_mm: 1}
  - hmi: {command: start, mode: passive_alternating, speed: 2.0, repetitions: 1}
  - expect: {state: running, within_ms: 100}
  - wait: {until: ready, timeout_s: 30}
checks:
  - setup: {}
  - final_state: {state: ready, fault: none}

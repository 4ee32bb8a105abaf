# yaml-language-server: $schema=../bench/schemas/scenario.schema.json
#
# Passive alternating crawl. Proves that the two handles follow the eq. 4 trajectory half a
# crawl cycle apart (shoulders in anti-phase, 180 deg of the 24 s fundamental), each side within
# the paper's 3 deg IK consistency, and that a per-patient range of motion is respected.
name: passive_alternating
description: >-
  Passive alternating crawl: the sides run 180 deg apart, each within 3 deg IK consistency, the
  joints stay inside the session's range of motion, and STOP ends the session in ready.
steps:
  - setup: {support_height_m: 0.22}
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - expect: {axis: setup.support_height, position_mm: 220, tol_mm: 1}
  - hmi:
      command: start
      mode: passive_alternating
      speed: 1.0
      rom_deg: {shoulder: [60, 130], elbow: [35, 85], wrist: [5, 40]}
  - wait: {until: "cycles >= 1", timeout_s: 40}
  - hmi: {command: stop}
  - expect: {state: stopping, within_ms: 100}
  - wait: {until: ready, timeout_s: 5}
checks:
  - ik_consistency: {max_deg: 3.0, side: left}
  - ik_consistency: {max_deg: 3.0, side: right}
  - phase: {expected_deg: 180}
  - range_of_motion: {}
  - final_state: {state: ready, fault: none}

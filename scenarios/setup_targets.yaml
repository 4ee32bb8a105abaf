# yaml-language-server: $schema=../bench/schemas/scenario.schema.json
#
# Setup to a patient's own targets (REQ-SET-001, REQ-SET-002). Proves that SETUP brings the bed
# lift, the abdominal support height and its fore-aft position to targets other than the device
# defaults, and the handles to the crawl's start pose, before ready; then a short session runs
# from there. A last SETUP raises the support by 4.9 mm: a move that small (up to 5 mm) is left to the
# actuator at its own 1 cm/s while the handles' approach takes a fraction of that, so ready
# must wait for the support (a firmware with a loose setup tolerance reports ready early).
name: setup_targets
description: >-
  SETUP to non-default support height, fore-aft position and bed lift: every axis within 1 mm and
  the handles at the start pose when ready; a short session runs from there; SETUP again to a
  support 4.9 mm higher is ready only once the support is there.
patient: female_p05
steps:
  - setup: {support_height_m: 0.17, support_fore_aft_m: 0.82, bed_lift_m: 0.62}
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 40}
  - expect: {axis: setup.support_fore_aft, position_mm: 820, tol_mm: 1}
  - hmi: {command: start, mode: passive_sync, speed: 2.0, repetitions: 1}
  - expect: {state: running, within_ms: 100}
  - wait: {until: ready, timeout_s: 30}
  - setup: {support_height_m: 0.1749, support_fore_aft_m: 0.82, bed_lift_m: 0.62}
  - hmi: {command: setup}
  - expect: {state: setup, within_ms: 100}
  - wait: {until: ready, timeout_s: 10}
  - expect: {axis: setup.support_height, position_mm: 174.9, tol_mm: 1}
checks:
  - setup: {}
  - final_state: {state: ready, fault: none}

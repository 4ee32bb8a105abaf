# yaml-language-server: $schema=../bench/schemas/scenario.schema.json
#
# Active training. Proves that when the patient pulls the handles against the set resistance
# the machine moves within its range of motion and speed limits, keeps below the force cap
# (no fault for a moderate pull), and that the bus load stays within budget.
name: active
description: >-
  Active training: a moderate patient pull against resistance 0.3 moves the handles within the
  range of motion and speed limits, without a force-cap fault.
steps:
  - setup: {}
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: active, resistance: 0.3}
  - expect: {state: running, mode: active, within_ms: 100}
  - effort: {side: both, force_N: [40, 0], for_s: 6, ramp_s: 0.5}
  - wait: {for_s: 6}
  - effort: {side: both, force_N: [-40, 0], for_s: 6, ramp_s: 0.5}
  - wait: {for_s: 6}
  - hmi: {command: stop}
  - wait: {until: ready, timeout_s: 5}
checks:
  - range_of_motion: {}
  - velocity_limit: {}
  - fk: {}
  - bus_load: {}
  - final_state: {state: ready, fault: none}

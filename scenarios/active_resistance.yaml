# yaml-language-server: $schema=../bench/schemas/scenario.schema.json
#
# Active training at three resistance levels (REQ-ACT-001, REQ-ACT-002). Proves that the handles
# yield to a steady pull along the crawl path as the admittance model says at each resistance
# (a firmware that ignores the level moves them at another rate), inside the range of motion and
# the speed limits, without a fault.
name: active_resistance
description: >-
  Active mode at resistance ${resistance}: a 60 N pull moves the handles along the crawl path as
  the admittance model predicts, within the limits, with no fault.
parametrize:
  resistance: [0.0, 0.5, 1.0]
steps:
  - setup: {}
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: active, resistance: "${resistance}"}
  - expect: {state: running, mode: active, within_ms: 100}
  - effort: {side: both, force_N: [60, 0], for_s: 5, ramp_s: 0.5}
  - wait: {for_s: 5}
  - effort: {side: both, force_N: [-30, 0], for_s: 3, ramp_s: 0.5}
  - wait: {for_s: 3}
  - hmi: {command: stop}
  - wait: {until: ready, timeout_s: 5}
checks:
  - active: {}
  - final_state: {state: ready, fault: none}

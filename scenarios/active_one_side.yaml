# yaml-language-server: $schema=../bench/schemas/scenario.schema.json
#
# Active training with one arm only (REQ-ACT-001). Proves that the push of either handle alone
# drives the crawl as the admittance model says: the model sums both handles' pull along the
# path, so a firmware that reads one side's sensor for both (a copy-paste of the left index)
# moves twice as fast for a left pull and not at all for a right one, though a pull of both
# arms together, as in active and active_resistance, moves it right.
name: active_one_side
description: >-
  Active mode at resistance 0.3 with the ${side} arm pushing alone (80 N footward, along the
  path at its start): the handles move along the crawl path as the admittance model predicts
  for that one push, with no fault.
parametrize:
  side: [left, right]
steps:
  - setup: {}
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: active, resistance: 0.3}
  - expect: {state: running, mode: active, within_ms: 100}
  - effort: {side: "${side}", force_N: [-80, 0], for_s: 5, ramp_s: 0.5}
  - wait: {for_s: 5}
  - hmi: {command: stop}
  - wait: {until: ready, timeout_s: 5}
checks:
  - active: {}
  - final_state: {state: ready, fault: none}

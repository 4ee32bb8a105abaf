# yaml-language-server: $schema=../bench/schemas/scenario.schema.json
#
# Speed scaling (REQ-MOT-002). Proves that the crawl's period is 24 s divided by the session's
# speed scale at slow, faster and the fastest speeds, that the joints follow eq. 4 on its warped
# time at each (REQ-MOT-001), and that a one-repetition session ends by itself in ready.
name: speed_scaling
description: >-
  At speed ${speed} the crawl's period is 24 s / ${speed} within 10 ms, the joints follow eq. 4
  and one repetition ends in ready with one cycle counted.
parametrize:
  speed: [0.5, 1.5, 2.0]
steps:
  - setup: {}
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: passive_sync, speed: "${speed}", repetitions: 1}
  - expect: {state: running, within_ms: 100}
  - wait: {until: ready, timeout_s: 60}
checks:
  - period: {}
  - cycle_count: {}
  - tracking: {}
  - final_state: {state: ready, fault: none}

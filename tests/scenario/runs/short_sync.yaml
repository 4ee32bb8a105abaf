# yaml-language-server: $schema=../../../bench/schemas/scenario.schema.json
#
# A short passive synchronous session for the oracle tests: four seconds of crawling at 200 %,
# then STOP. Proves tracking, IK/FK consistency, message cycle times and the end-to-end checks.
name: short_sync
description: Four seconds of synchronous crawl at double speed, then a stop; tracking and bus.
steps:
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: passive_sync, speed: 2.0, repetitions: 1}
  - wait: {for_s: 4}
  - hmi: {command: stop}
  - wait: {until: ready, timeout_s: 10}
checks:
  - tracking: {}
  - ik_consistency: {}
  - cycle_times: {}
  - e2e: {}
  - final_state: {state: ready, fault: none}

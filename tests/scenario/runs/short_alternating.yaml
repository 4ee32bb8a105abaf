# yaml-language-server: $schema=../../../bench/schemas/scenario.schema.json
#
# A short passive alternating session for the oracle tests: one 12 s crawl cycle at 200 %.
# Proves phase 180 deg, tracking, range of motion and the end-to-end checks on a short run.
name: short_alternating
description: One alternating crawl cycle at double speed, judged on phase, tracking and ROM.
steps:
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: passive_alternating, speed: 2.0, repetitions: 1}
  - expect: {state: running, within_ms: 100}
  - wait: {until: ready, timeout_s: 40}
checks:
  - tracking: {}
  - phase: {expected_deg: 180}
  - range_of_motion: {}
  - final_state: {state: ready, fault: none}

# expect: semantic 5: the waits add up to 25 s, more than timeout_s 10
# yaml-language-server: $schema=../../../bench/schemas/scenario.schema.json
name: waits_exceed_timeout
description: waits longer than the timeout
timeout_s: 10  # <- here
steps:
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 8}
  - hmi: {command: start, mode: passive_sync, speed: 1.0}
  - wait: {for_s: 5}
  - wait: {for_s: 20}
checks:
  - tracking: {max_deg: 0.05}

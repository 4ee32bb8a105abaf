# expect: schema 9: value -1 out of range: must be > 0
# yaml-language-server: $schema=../../../bench/schemas/scenario.schema.json
name: negative_duration
description: a negative wait
steps:
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: passive_sync, speed: 1.0}
  - wait: {for_s: -1}  # <- here
checks:
  - tracking: {max_deg: 1.0}

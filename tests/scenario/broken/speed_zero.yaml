# expect: schema 8: value 0 out of range: must be > 0
# yaml-language-server: $schema=../../../bench/schemas/scenario.schema.json
name: speed_zero
description: speed 0
steps:
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: passive_sync, speed: 0}  # <- here
  - wait: {for_s: 5}
checks:
  - tracking: {max_deg: 1.0}

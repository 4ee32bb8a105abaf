# expect: schema 11: value 0 out of range: must be > 0
# yaml-language-server: $schema=../../../bench/schemas/scenario.schema.json
name: tolerance_zero
description: a zero tolerance
steps:
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: passive_sync, speed: 1.0}
  - wait: {for_s: 5}
checks:
  - tracking: {max_deg: 0}  # <- here

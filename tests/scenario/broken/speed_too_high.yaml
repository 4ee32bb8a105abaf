# expect: schema 8: must be <= 2
# yaml-language-server: $schema=../../../bench/schemas/scenario.schema.json
name: speed_too_high
description: speed above the machine's scale
steps:
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: passive_sync, speed: 2.5}  # <- here
  - wait: {for_s: 5}
checks:
  - tracking: {max_deg: 1.0}

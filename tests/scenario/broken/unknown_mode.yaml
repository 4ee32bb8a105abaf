# expect: schema 8: 'passive_synch' is not one of
# yaml-language-server: $schema=../../../bench/schemas/scenario.schema.json
name: unknown_mode
description: a misspelt mode
steps:
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: passive_synch, speed: 1.0}  # <- here
  - wait: {for_s: 5}
checks:
  - tracking: {max_deg: 1.0}

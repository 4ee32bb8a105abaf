# expect: schema 5: expected integer, got 'abc'
# yaml-language-server: $schema=../../../bench/schemas/scenario.schema.json
name: wrong_type_seed
description: seed is not a number
seed: abc  # <- here
steps:
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: passive_sync, speed: 1.0}
  - wait: {for_s: 5}
checks:
  - tracking: {max_deg: 1.0}

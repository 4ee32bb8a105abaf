# expect: yaml 6: duplicate key 'seed'
# yaml-language-server: $schema=../../../bench/schemas/scenario.schema.json
name: duplicate_key
description: seed given twice
seed: 1
seed: 2  # <- here
steps:
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: passive_sync, speed: 1.0}
  - wait: {for_s: 5}
checks:
  - tracking: {max_deg: 1.0}

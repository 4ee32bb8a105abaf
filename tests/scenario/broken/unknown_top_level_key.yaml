# expect: schema 5: unknown key 'stpes'; did you mean 'steps'?
# yaml-language-server: $schema=../../../bench/schemas/scenario.schema.json
name: unknown_top_level_key
description: steps misspelt
stpes:  # <- here
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: passive_sync, speed: 1.0}
  - wait: {for_s: 5}
checks:
  - tracking: {max_deg: 1.0}

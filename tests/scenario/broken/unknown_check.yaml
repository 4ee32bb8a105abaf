# expect: schema 11: unknown key 'trackng'; did you mean 'tracking'?
# yaml-language-server: $schema=../../../bench/schemas/scenario.schema.json
name: unknown_check
description: a misspelt check
steps:
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: passive_sync, speed: 1.0}
  - wait: {for_s: 5}
checks:
  - trackng: {max_deg: 1.0}  # <- here

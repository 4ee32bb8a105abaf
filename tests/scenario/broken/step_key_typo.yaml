# expect: schema 6: unknown key 'comand'; did you mean 'command'?
# yaml-language-server: $schema=../../../bench/schemas/scenario.schema.json
name: step_key_typo
description: a misspelt hmi key
steps:
  - hmi: {comand: setup}  # <- here
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: passive_sync, speed: 1.0}
  - wait: {for_s: 5}
checks:
  - tracking: {max_deg: 1.0}

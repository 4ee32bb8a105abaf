# expect: semantic 7: unknown condition 'redy'; did you mean 'ready'?
# yaml-language-server: $schema=../../../bench/schemas/scenario.schema.json
name: unknown_until
description: a misspelt state to wait for
steps:
  - hmi: {command: setup}
  - wait: {until: redy, timeout_s: 30}  # <- here
  - hmi: {command: start, mode: passive_sync, speed: 1.0}
  - wait: {for_s: 5}
checks:
  - tracking: {max_deg: 1.0}

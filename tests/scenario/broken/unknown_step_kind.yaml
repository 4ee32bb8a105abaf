# expect: schema 9: unknown key 'sleep'; did you mean
# yaml-language-server: $schema=../../../bench/schemas/scenario.schema.json
name: unknown_step_kind
description: a step kind that does not exist
steps:
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: passive_sync, speed: 1.0}
  - sleep: {for_s: 5}  # <- here
checks:
  - tracking: {max_deg: 1.0}

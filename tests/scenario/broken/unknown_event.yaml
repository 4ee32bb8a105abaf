# expect: schema 10: unknown key 'lightning'
# yaml-language-server: $schema=../../../bench/schemas/scenario.schema.json
name: unknown_event
description: an event that cannot be injected
steps:
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: passive_sync, speed: 1.0}
  - wait: {for_s: 5}
  - inject: {lightning: strike}  # <- here
checks:
  - tracking: {max_deg: 1.0}

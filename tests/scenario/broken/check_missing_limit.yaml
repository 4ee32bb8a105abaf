# expect: schema 11: missing key 'event'
# yaml-language-server: $schema=../../../bench/schemas/scenario.schema.json
name: check_missing_limit
description: a reaction check that names no event
steps:
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: passive_sync, speed: 1.0}
  - wait: {for_s: 5}
checks:
  - reaction: {}  # <- here

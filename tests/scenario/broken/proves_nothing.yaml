# expect: semantic 5: the scenario proves nothing
# yaml-language-server: $schema=../../../bench/schemas/scenario.schema.json
name: proves_nothing
description: no checks and no expect steps
steps:  # <- here
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: passive_sync, speed: 1.0}
  - wait: {for_s: 5}

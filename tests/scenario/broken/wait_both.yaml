# expect: semantic 9: give either for_s or until
# yaml-language-server: $schema=../../../bench/schemas/scenario.schema.json
name: wait_both
description: a wait with a time and a condition
steps:
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: passive_sync, speed: 1.0}
  - wait: {for_s: 5, until: ready}  # <- here
checks:
  - tracking: {max_deg: 1.0}

# expect: semantic 8: 'resistance' only goes with mode 'active'
# yaml-language-server: $schema=../../../bench/schemas/scenario.schema.json
name: resistance_in_passive
description: resistance in a passive session
steps:
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: passive_sync, resistance: 0.5}  # <- here
  - wait: {for_s: 5}
checks:
  - tracking: {max_deg: 1.0}

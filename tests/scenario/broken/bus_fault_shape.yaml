# expect: schema 10: expected object, got 'drop'
# yaml-language-server: $schema=../../../bench/schemas/scenario.schema.json
name: bus_fault_shape
description: a bus fault given as a bare kind
steps:
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: passive_sync, speed: 1.0}
  - wait: {for_s: 5}
  - inject: {bus_fault: drop}  # <- here
checks:
  - tracking: {max_deg: 1.0}

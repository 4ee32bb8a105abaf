# expect: schema 11: did you mean 'bad_crc'?
# yaml-language-server: $schema=../../../bench/schemas/scenario.schema.json
name: bus_fault_kind
description: an unknown bus fault kind
steps:
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: passive_sync, speed: 1.0}
  - wait: {for_s: 5}
  - inject:
      bus_fault: {kind: bad_crcs}  # <- here
checks:
  - tracking: {max_deg: 1.0}

# expect: schema 5: expected string
# yaml-language-server: $schema=../../../bench/schemas/scenario.schema.json
name: bus_spec_mapping
description: the bus spec as a mapping
bus: {interface: socketcan, channel: vcan0}  # <- here
steps:
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: passive_sync, speed: 1.0}
  - wait: {for_s: 5}
checks:
  - tracking: {max_deg: 1.0}

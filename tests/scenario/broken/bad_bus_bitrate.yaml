# expect: semantic 5: bitrate 'fast' is not a positive integer
# yaml-language-server: $schema=../../../bench/schemas/scenario.schema.json
name: bad_bus_bitrate
description: a bitrate that is not a number
bus: pcan:PCAN_USBBUS1@fast  # <- here
steps:
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: passive_sync, speed: 1.0}
  - wait: {for_s: 5}
checks:
  - tracking: {max_deg: 1.0}

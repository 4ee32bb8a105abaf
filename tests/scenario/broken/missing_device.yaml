# expect: semantic 5: device file not found
# yaml-language-server: $schema=../../../bench/schemas/scenario.schema.json
name: missing_device
description: a device file that does not exist
device: ../../../assets/no_such_device.yaml  # <- here
steps:
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: passive_sync, speed: 1.0}
  - wait: {for_s: 5}
checks:
  - tracking: {max_deg: 1.0}

# expect: schema 10: did you mean 'left.handle_x'?
# yaml-language-server: $schema=../../../bench/schemas/scenario.schema.json
name: unknown_axis
description: a drive fault on an axis that does not exist
steps:
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: passive_sync, speed: 1.0}
  - wait: {for_s: 5}
  - inject: {drive_fault: left.handlex}  # <- here
checks:
  - tracking: {max_deg: 1.0}

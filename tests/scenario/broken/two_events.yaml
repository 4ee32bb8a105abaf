# expect: semantic 10: exactly one event
# yaml-language-server: $schema=../../../bench/schemas/scenario.schema.json
name: two_events
description: two events in one inject step
steps:
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: passive_sync, speed: 1.0}
  - wait: {for_s: 5}
  - inject: {estop: press, drive_fault: tail.bend}  # <- here
checks:
  - tracking: {max_deg: 1.0}

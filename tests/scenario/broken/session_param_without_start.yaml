# expect: semantic 10: 'speed' only goes with command 'start'
# yaml-language-server: $schema=../../../bench/schemas/scenario.schema.json
name: session_param_without_start
description: a speed sent with STOP
steps:
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: passive_sync, speed: 1.0}
  - wait: {for_s: 5}
  - hmi: {command: stop, speed: 1.0}  # <- here
checks:
  - tracking: {max_deg: 1.0}

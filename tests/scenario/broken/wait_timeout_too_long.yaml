# expect: semantic 7: timeout_s 300 is longer than the scenario's timeout_s 120
# yaml-language-server: $schema=../../../bench/schemas/scenario.schema.json
name: wait_timeout_too_long
description: a wait that outlasts the scenario
steps:
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 300}  # <- here
  - hmi: {command: start, mode: passive_sync, speed: 1.0}
  - wait: {for_s: 5}
checks:
  - tracking: {max_deg: 0.05}

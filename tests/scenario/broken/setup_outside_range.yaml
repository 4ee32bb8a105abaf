# expect: semantic 6: outside the device's range [0.15, 0.25] m
# yaml-language-server: $schema=../../../bench/schemas/scenario.schema.json
name: setup_outside_range
description: a support height the machine cannot reach
steps:
  - setup: {support_height_m: 0.30}  # <- here
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: passive_sync, speed: 1.0}
  - wait: {for_s: 5}
checks:
  - tracking: {max_deg: 1.0}

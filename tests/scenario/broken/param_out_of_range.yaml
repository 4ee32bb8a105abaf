# expect: schema 8: must be > 0 (used at steps[2].hmi.speed
# yaml-language-server: $schema=../../../bench/schemas/scenario.schema.json
name: param_out_of_range
description: a parametrised speed of 0
parametrize:
  speed:
    - 0.5
    - 0  # <- here
steps:
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: passive_sync, speed: "${speed}"}
  - wait: {for_s: 5}
checks:
  - tracking: {max_deg: 0.05}

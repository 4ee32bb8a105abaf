# expect: params 8: in both params and parametrize
# yaml-language-server: $schema=../../../bench/schemas/scenario.schema.json
name: param_in_both
description: a parameter defined twice
params:
  speed: 1.0
parametrize:
  speed: [0.5, 1.0]  # <- here
steps:
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: passive_sync, speed: "${speed}"}
  - wait: {for_s: 5}
checks:
  - tracking: {max_deg: 1.0}

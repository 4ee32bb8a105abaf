# expect: params 10: undefined parameter '${sped}'; did you mean 'speed'?
# yaml-language-server: $schema=../../../bench/schemas/scenario.schema.json
name: undefined_param
description: a misspelt parameter
params:
  speed: 1.0
steps:
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: passive_sync, speed: "${sped}"}  # <- here
  - wait: {for_s: 5}
checks:
  - tracking: {max_deg: 1.0}

# expect: yaml 10: quote a parameter: "${name}"
# yaml-language-server: $schema=../../../bench/schemas/scenario.schema.json
name: unquoted_param_in_flow
description: a parameter unquoted in a flow mapping
params:
  speed: 1.0
steps:
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: passive_sync, speed: ${speed}}  # <- here
  - wait: {for_s: 5}
checks:
  - tracking: {max_deg: 1.0}

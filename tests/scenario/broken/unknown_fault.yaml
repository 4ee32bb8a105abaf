# expect: schema 10: did you mean 'estop'?
# yaml-language-server: $schema=../../../bench/schemas/scenario.schema.json
name: unknown_fault
description: a misspelt fault code
steps:
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: passive_sync, speed: 1.0}
  - wait: {for_s: 5}
  - expect: {fault: estopp}  # <- here
checks:
  - tracking: {max_deg: 1.0}

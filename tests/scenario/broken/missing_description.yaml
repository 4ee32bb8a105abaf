# expect: schema 3: missing key 'description'
# yaml-language-server: $schema=../../../bench/schemas/scenario.schema.json
name: missing_description  # <- here
steps:
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: passive_sync, speed: 1.0}
  - wait: {for_s: 5}
checks:
  - tracking: {max_deg: 1.0}

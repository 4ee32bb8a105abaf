# expect: yaml 7: malformed YAML
# yaml-language-server: $schema=../../../bench/schemas/scenario.schema.json
name: malformed_yaml
description: an unclosed flow mapping
steps:
  - hmi: {command: setup
  - wait: {for_s: 1}  # <- here
checks:
  - tracking: {max_deg: 1.0}

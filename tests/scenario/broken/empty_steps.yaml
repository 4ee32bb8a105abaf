# expect: schema 5: expected minItems 1
# yaml-language-server: $schema=../../../bench/schemas/scenario.schema.json
name: empty_steps
description: no steps
steps: []  # <- here
checks:
  - tracking: {max_deg: 1.0}

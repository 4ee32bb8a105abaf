# expect: schema 6: 'lateral_bnd' is not one of 'passive_sync'
# yaml-language-server: $schema=../../../bench/schemas/scenario.schema.json
name: unknown_feature
description: a scenario that requires a feature no firmware has
requires:
  - lateral_bnd  # <- here
steps:
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
checks:
  - final_state: {state: ready}

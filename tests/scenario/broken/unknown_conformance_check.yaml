# expect: schema 6: 'trackin' is not one of 'active'
# yaml-language-server: $schema=../../../bench/schemas/scenario.schema.json
name: unknown_conformance_check
description: opting out of a check that is not judged on every run
skip_conformance:
  - trackin  # <- here
steps:
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
checks:
  - final_state: {state: ready}

# expect: semantic 8: not a finite number
# yaml-language-server: $schema=../../../bench/schemas/scenario.schema.json
name: nan_number
description: a wait of NaN seconds
steps:
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - wait: {for_s: .nan}  # <- here
checks:
  - final_state: {state: ready}

# expect: semantic 8: 'unchecked' only goes with command 'start'
# yaml-language-server: $schema=../../../bench/schemas/scenario.schema.json
name: unchecked_without_start
description: unchecked marks a START meant to be refused; another command has no values to check
steps:
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: stop, unchecked: true}  # <- here
checks:
  - final_state: {state: idle}

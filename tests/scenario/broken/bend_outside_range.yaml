# expect: semantic 8: outside the tail's bend range [-15, 15] deg
# yaml-language-server: $schema=../../../bench/schemas/scenario.schema.json
name: bend_outside_range
description: a bend beyond the stage
steps:
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: lateral_bend, bend_deg: 20}  # <- here
  - wait: {for_s: 5}
checks:
  - lost_steps: {max_steps: 0}

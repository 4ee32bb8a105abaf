# expect: semantic 10: 1700 mm outside the left.handle_x range [800, 1600] mm
# yaml-language-server: $schema=../../../bench/schemas/scenario.schema.json
name: expect_outside_travel
description: a handle position beyond its travel
steps:
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: passive_sync, speed: 1.0}
  - wait: {for_s: 5}
  - expect: {axis: left.handle_x, position_mm: 1700, tol_mm: 1}  # <- here
checks:
  - tracking: {max_deg: 1.0}

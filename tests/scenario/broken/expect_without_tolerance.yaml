# expect: semantic 10: needs position_mm and tol_mm
# yaml-language-server: $schema=../../../bench/schemas/scenario.schema.json
name: expect_without_tolerance
description: an axis position with no tolerance
steps:
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: passive_sync, speed: 1.0}
  - wait: {for_s: 5}
  - expect: {axis: setup.bed_lift, position_mm: 500}  # <- here
checks:
  - tracking: {max_deg: 1.0}

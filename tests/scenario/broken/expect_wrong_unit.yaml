# expect: semantic 10: tail.bend is a rotary axis: give position_deg, tol_deg
# yaml-language-server: $schema=../../../bench/schemas/scenario.schema.json
name: expect_wrong_unit
description: a bend expected in millimetres
steps:
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: passive_sync, speed: 1.0}
  - wait: {for_s: 5}
  - expect: {axis: tail.bend, position_mm: 10, tol_mm: 1}  # <- here
checks:
  - tracking: {max_deg: 1.0}

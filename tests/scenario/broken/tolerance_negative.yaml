# expect: schema 11: value -2 out of range: must be > 0
# yaml-language-server: $schema=../../../bench/schemas/scenario.schema.json
name: tolerance_negative
description: a negative phase tolerance
steps:
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: passive_sync, speed: 1.0}
  - wait: {for_s: 5}
checks:
  - phase: {expected_deg: 0, tol_deg: -2}  # <- here

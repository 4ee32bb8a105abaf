# expect: semantic 13: qb_deg has 5 joints, qa_deg has 6
# yaml-language-server: $schema=../../../bench/schemas/scenario.schema.json
name: jtraj_length_mismatch
description: jtraj end points of different lengths
steps:
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: passive_sync, speed: 1.0}
  - wait: {for_s: 5}
checks:
  - jtraj_case:
      qa_deg: [0, 0, 90, 25.7, 30, 0]
      qb_deg: [0, 0, 90, 22.5, 0]  # <- here
      duration_s: 2
      step_s: 0.1
      tol_deg: 1.0e-6

# expect: semantic 5: unknown patient 'male_p96'; did you mean 'male_p95'?
# yaml-language-server: $schema=../../../bench/schemas/scenario.schema.json
name: unknown_patient
description: a patient that is not shipped
patient: male_p96  # <- here
steps:
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: passive_sync, speed: 1.0}
  - wait: {for_s: 5}
checks:
  - tracking: {max_deg: 1.0}

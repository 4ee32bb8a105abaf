# expect: semantic 5: patient file not found
# yaml-language-server: $schema=../../../bench/schemas/scenario.schema.json
name: missing_patient_file
description: a patient path that does not exist
patient: patients/nobody.yaml  # <- here
steps:
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: passive_sync, speed: 1.0}
  - wait: {for_s: 5}
checks:
  - tracking: {max_deg: 1.0}

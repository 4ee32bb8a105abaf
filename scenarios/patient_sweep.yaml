# yaml-language-server: $schema=../bench/schemas/scenario.schema.json
#
# Patient sweep. Proves that the passive crawl works for every shipped anthropometry, from the
# 5th-percentile woman to the 95th-percentile man and the paper's own patient, at half and full
# speed: IK consistency within 3 deg and the joints inside the machine's ranges for each.
name: patient_sweep
description: >-
  Passive synchronous crawl for patient ${patient} at speed ${speed}: IK consistency within
  3 deg and the joints inside the machine's ranges.
patient: ${patient}
parametrize:
  patient: [female_p05, male_p50, male_p95, default]
  speed: [0.5, 1.0]
steps:
  - setup: {}
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: passive_sync, speed: "${speed}", repetitions: 1}
  - wait: {until: "cycles >= 1", timeout_s: 60}
  - wait: {until: ready, timeout_s: 5}
checks:
  - ik_consistency: {max_deg: 3.0}
  - tracking: {}
  - range_of_motion: {}
  - final_state: {state: ready, fault: none}

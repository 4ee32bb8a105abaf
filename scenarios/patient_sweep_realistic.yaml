# yaml-language-server: $schema=../bench/schemas/scenario.schema.json
#
# Patient sweep on the realistic patient (moving shoulder centre, hand compliant on the grip,
# passive joint moments; bench.plant.person), the twin of patient_sweep (the rigid patient, the
# chain the firmware is told). Proves that the passive crawl works for every shipped
# anthropometry, from the 5th-percentile woman to the 95th-percentile man and the paper's own
# patient, at half and full speed, with the therapist's lengths right: IK of the handle pose
# with the entered chain within 3 deg of the true joints (REQ-KIN-001, the paper's anchor), the
# true joints inside the machine's ranges and their anatomical ranges, and no handle force that
# the force plausibility stop (REQ-SAFE-013) would take for a chain that does not fit.
name: patient_sweep_realistic
description: >-
  Passive synchronous crawl for the realistic patient ${patient} at speed ${speed}: IK
  consistency within 3 deg, the true joints inside the machine's and their anatomical ranges.
patient: ${patient}
patient_model: realistic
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
  - overstretch: {}
  - passive_moment: {}
  - final_state: {state: ready, fault: none}

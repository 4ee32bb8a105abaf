# yaml-language-server: $schema=../bench/schemas/scenario.schema.json
#
# Patient mismatch. Proves the true joints stay inside their anatomical ranges for entry errors
# of -3 to +3 cm, and measures how wrong the entered limb lengths may be. The tape measure is
# off by centimetres; the firmware computes the crawl with the lengths it is told
# (Hmi_PatientSetup), the plant moves the true patient (the realistic model: moving shoulder
# centre, hand compliant on the grip, passive joint moments). One run per combination of entered
# forearm and upper arm errors, -3 to +3 cm, on a passive synchronous crawl.
#
# In detail: whatever the entry error in that band, the true patient's joints stay inside their
# anatomical ranges (overstretch, REQ-PAT-001) and their tissues bear no more than REQ-PAT-002's
# moment, whether the crawl completes or the controller stops it because the handle force does
# not fit the entered chain (REQ-SAFE-013: from about +4.5 cm of total excess length, e.g. the
# forearm +1.5 and the upper arm +3 cm). It measures, without judging: the IK error of the entered
# chain against the true joints (REQ-KIN-001 holds only near a zero entry error) and how far the
# true joints leave the prescribed range of motion (the firmware, which knows only the entered
# chain, cannot see it; range_of_motion is therefore left out here and plotted instead). Plot and
# table: `bench perf mismatch REPORT_DIR` after `bench run scenarios/patient_mismatch.yaml --report
# REPORT_DIR` (writes REPORT_DIR/patient_mismatch.png).
name: patient_mismatch
description: >-
  Passive crawl of the realistic patient with the forearm entered ${forearm_mm} mm and the upper
  arm ${upper_arm_mm} mm off the true lengths: the true joints stay inside their anatomical range.
patient_model: realistic
entered: {forearm_mm: "${forearm_mm}", upper_arm_mm: "${upper_arm_mm}"}
parametrize:
  forearm_mm: [-30, -15, 0, 15, 30]
  upper_arm_mm: [-30, 0, 30]
skip_conformance: [range_of_motion]
steps:
  - setup: {}
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: passive_sync, speed: 1.0, repetitions: 1}
  # the crawl and its stop ramp (about 28 s), or the force plausibility stop (REQ-SAFE-013)
  # where the entered arm is too long for the patient to follow: either way the true joints
  # must stay inside their ranges
  - wait: {for_s: 30}
checks:
  - overstretch: {}
  - passive_moment: {}

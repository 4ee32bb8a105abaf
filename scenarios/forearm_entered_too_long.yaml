# yaml-language-server: $schema=../bench/schemas/scenario.schema.json
#
# Safety: the forearm entered 4 cm too long. Proves the firmware stops the crawl before the true
# elbow passes its anatomical range by more than 5 deg. The firmware plans the crawl for a
# longer arm than the patient's and reaches further than the patient can follow: the true elbow
# is drawn straighter than the firmware's chain says (it believes the elbow is inside its range of
# motion). The patient is a P50 man whose elbows lack the last 20 deg of extension (a flexion
# contracture, assets/patients/male_p50_elbow_contracture.yaml), on the realistic model: the
# elbow's tissues resist past 20 deg and the handle force sensors measure it.
#
# In detail: the firmware stops the crawl (REQ-SAFE-013: the handle force does not fit the entered
# chain) before the true elbow passes its anatomical range by more than REQ-PAT-001's 5 deg, and
# before its tissues bear more than REQ-PAT-002's moment. Without that stop the crawl runs on and
# takes the elbow 4.5 deg past its range with a 59 N pull on the handles (the reference before
# REQ-SAFE-013; a 5 cm error goes past the limit). The true elbow leaves the prescribed range of
# motion before any force shows it: no firmware that knows only the entered chain can see that
# (range_of_motion is left out; patient_mismatch plots it against the entry error).
name: forearm_entered_too_long
description: >-
  The forearm entered 4 cm too long for a patient with an elbow flexion contracture: the
  firmware stops the passive crawl on the implausible handle force before the true elbow is
  taken more than 5 deg past its anatomical range.
patient: male_p50_elbow_contracture
patient_model: realistic
entered: {forearm_mm: 40}
requires: [force_plausibility]
skip_conformance: [range_of_motion]
steps:
  - setup: {}
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: passive_sync, speed: 1.0, repetitions: 1}
  - expect: {state: fault, fault: force_cap, within_ms: 30000, verifies: [REQ-SAFE-013]}
  - wait: {for_s: 1.0}
checks:
  - overstretch: {side: both, joint: elbow}
  - passive_moment: {}
  - final_state: {state: fault, fault: force_cap}

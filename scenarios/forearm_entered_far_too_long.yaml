# yaml-language-server: $schema=../bench/schemas/scenario.schema.json
#
# Safety: the forearm entered 6 cm too long. Proves what forearm_entered_too_long proves
# (REQ-SAFE-013: the firmware stops the passive crawl on the implausible handle force), with an
# error large enough that a firmware without that stop breaks the patient's own limits: on this
# P50 man with an elbow flexion contracture the crawl then takes the true elbow 7.6 deg past its
# anatomical range (REQ-PAT-001: 5 deg) and its tissues bear 4.9 N m (REQ-PAT-002: 4 N m). The
# reference stops after 8.3 s of crawl with the elbow 1.8 deg past its range's end (1.4 N m). At
# 4 cm (forearm_entered_too_long) the same firmware stays just inside both limits (4.5 deg), and
# only the missing stop shows it; an upper arm entered 6 cm too long behaves alike (6.8 deg and
# 4.2 N m without the stop).
name: forearm_entered_far_too_long
description: >-
  The forearm entered 6 cm too long for a patient with an elbow flexion contracture: the
  firmware stops the passive crawl on the implausible handle force before the true elbow is
  taken more than 5 deg past its anatomical range or its tissues bear more than 4 N m.
patient: male_p50_elbow_contracture
patient_model: realistic
entered: {forearm_mm: 60}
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
  - overstretch: {}
  - passive_moment: {}
  - final_state: {state: fault, fault: force_cap}

# yaml-language-server: $schema=../bench/schemas/scenario.schema.json
#
# Correction training, to the patient's left (+10 deg) and right (-10 deg). Proves that the tail
# stepper bends the patient to the target angle on the side asked first and holds it, loses no
# steps on the way, and returns to ready when the hold is over.
name: lateral_bend
description: >-
  Lateral bend to ${bend} deg: the tail stage reaches it within 0.5 deg and holds it for 5 s
  with no lost steps, then the session ends in ready.
parametrize:
  bend: [10, -10]
steps:
  - setup: {}
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: lateral_bend, bend_deg: "${bend}", hold_s: 5, repetitions: 1}
  - wait: {until: running, timeout_s: 1}
  - expect: {axis: tail.bend, position_deg: "${bend}", tol_deg: 0.5, within_ms: 10000}
  - wait: {until: ready, timeout_s: 40}
checks:
  - bend_angle: {target_deg: "${bend}"}
  - lost_steps: {max_steps: 0}
  - velocity_limit: {}
  - final_state: {state: ready, fault: none}

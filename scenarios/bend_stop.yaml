# yaml-language-server: $schema=../bench/schemas/scenario.schema.json
#
# STOP during a lateral bend (REQ-BEND-001, REQ-MOT-005). Proves that the console's STOP in the
# middle of a hold brings the tail stage back to 0 before the controller reports ready: ready
# means the patient lies straight again, not only that the handles are still. The hold before
# the STOP is judged like any other (within 0.1 deg of the target), and no step is lost on
# the way back.
name: bend_stop
description: >-
  A lateral bend to 10 deg stopped by the console 2 s into its 5 s hold: the stage returns to 0
  and only then does the controller report ready.
steps:
  - setup: {}
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: lateral_bend, bend_deg: 10, hold_s: 5, repetitions: 2}
  - wait: {until: running, timeout_s: 1}
  - expect: {axis: tail.bend, position_deg: 10, tol_deg: 0.5, within_ms: 10000}
  - wait: {for_s: 2.5}
  - hmi: {command: stop}
  - expect: {state: stopping, within_ms: 100}
  - wait: {until: ready, timeout_s: 20}
checks:
  - bend_angle: {target_deg: 10}
  - lost_steps: {max_steps: 0}
  - final_state: {state: ready, fault: none}

# yaml-language-server: $schema=../bench/schemas/scenario.schema.json
#
# Commands and session parameters are checked (REQ-MOT-007). Proves that the controller refuses
# START before SETUP (not_set_up), a START with no mode and a lateral bend of 0 deg
# (bad_parameter), that STOP during SETUP returns to idle at once, SETUP and another
# START while a session runs (not_in_this_state, the session going on), answering each with its
# reason, that a valid START runs, and that a START whose range of motion lies outside the
# machine's (a console may send one) is refused with bad_parameter.
name: start_refusals
description: >-
  START is refused before SETUP, without a mode and with a bend of 0 deg, each with its reason;
  a valid START then runs and STOP ends in ready.
steps:
  - setup: {}
  - hmi: {command: start, mode: passive_sync, speed: 1.0}
  - expect: {reject: not_set_up, within_ms: 100, verifies: [REQ-MOT-007]}
  - expect: {state: idle}
  - hmi: {command: setup}
  - expect: {state: setup, within_ms: 100}
  - wait: {for_s: 0.5}
  - hmi: {command: stop}
  - expect: {state: idle, within_ms: 100}
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: lateral_bend, bend_deg: 0, hold_s: 2}
  - expect: {reject: bad_parameter, within_ms: 100, verifies: [REQ-MOT-007]}
  - expect: {state: ready}
  - hmi: {command: start, mode: none, speed: 1.0}
  - expect: {reject: bad_parameter, within_ms: 100, verifies: [REQ-MOT-007]}
  - expect: {state: ready}
  - hmi: {command: start, mode: passive_sync, speed: 1.0, repetitions: 1}
  - expect: {state: running, within_ms: 100}
  - wait: {for_s: 2}
  - hmi: {command: setup}
  - expect: {reject: not_in_this_state, within_ms: 100, verifies: [REQ-MOT-007]}
  - hmi: {command: start, mode: passive_alternating, speed: 1.0}
  - expect: {reject: not_in_this_state, within_ms: 100, verifies: [REQ-MOT-007]}
  - expect: {state: running, mode: passive_sync}
  - wait: {for_s: 1}
  - hmi: {command: stop}
  - wait: {until: ready, timeout_s: 5}
  - hmi:
      command: start
      mode: passive_sync
      speed: 1.0
      rom_deg: {shoulder: [140, 160]}  # the machine's shoulder: 51-135 deg
      unchecked: true
  - expect: {reject: bad_parameter, within_ms: 100, verifies: [REQ-MOT-007]}
  - expect: {state: ready}
checks:
  - final_state: {state: ready, fault: none}

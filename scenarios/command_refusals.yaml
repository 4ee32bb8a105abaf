# yaml-language-server: $schema=../bench/schemas/scenario.schema.json
#
# Commands out of their state are refused and change nothing (REQ-MOT-008). Proves that the
# controller refuses, with reason not_in_this_state and without leaving its state, STOP and RESET
# in ready, RESET while a session runs (the session going on), START during SETUP, and STOP and
# RESET in idle; and in fault every command but RESET with fault_active (no SETUP, START or STOP
# skips the RESET); RESET then returns to idle and a new session runs. It starts with half a
# second of idle after power-up, no command sent: every cyclic message, the command reply
# among them, goes out from the controller's first cycle, not from its first command.
name: command_refusals
description: >-
  STOP and RESET in ready, RESET while running, START in setup, STOP and RESET in idle are
  refused with not_in_this_state and change nothing; in fault SETUP, START and STOP are refused
  with fault_active; RESET returns to idle and SETUP to ready.
steps:
  - wait: {for_s: 0.5}
  - setup: {}
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: stop}
  - expect: {reject: not_in_this_state, within_ms: 100, verifies: [REQ-MOT-008]}
  - expect: {state: ready}
  - hmi: {command: reset}
  - expect: {reject: not_in_this_state, within_ms: 100, verifies: [REQ-MOT-008]}
  - expect: {state: ready}
  - hmi: {command: start, mode: passive_sync, speed: 1.0}
  - expect: {state: running, within_ms: 100}
  - wait: {for_s: 2}
  - hmi: {command: reset}
  - expect: {reject: not_in_this_state, within_ms: 100, verifies: [REQ-MOT-008]}
  - expect: {state: running, mode: passive_sync}
  - wait: {for_s: 1}
  - inject: {drive_fault: right.handle_x}
  - expect: {state: fault, fault: drive_fault, within_ms: 50}
  - wait: {for_s: 0.3}
  - hmi: {command: setup}
  - expect: {reject: fault_active, within_ms: 100, verifies: [REQ-MOT-008]}
  - expect: {state: fault, fault: drive_fault}
  - hmi: {command: start, mode: passive_sync, speed: 1.0}
  - expect: {reject: fault_active, within_ms: 100, verifies: [REQ-MOT-008]}
  - expect: {state: fault, fault: drive_fault}
  - hmi: {command: stop}
  - expect: {reject: fault_active, within_ms: 100, verifies: [REQ-MOT-008]}
  - expect: {state: fault, fault: drive_fault}
  - hmi: {command: reset}
  - expect: {state: idle, fault: none, within_ms: 100}
  - hmi: {command: stop}
  - expect: {reject: not_in_this_state, within_ms: 100, verifies: [REQ-MOT-008]}
  - expect: {state: idle}
  - hmi: {command: reset}
  - expect: {reject: not_in_this_state, within_ms: 100, verifies: [REQ-MOT-008]}
  - expect: {state: idle}
  - hmi: {command: setup}
  - expect: {state: setup, within_ms: 100}
  - hmi: {command: start, mode: passive_sync, speed: 1.0}
  - expect: {reject: not_in_this_state, within_ms: 100, verifies: [REQ-MOT-008]}
  - expect: {state: setup}
  - wait: {until: ready, timeout_s: 30}
checks:
  - reaction: {event: drive_fault}
  - final_state: {state: ready, fault: none}

# yaml-language-server: $schema=../../bench/schemas/scenario.schema.json
#
# Drive fault during the setup approach. Proves that a drive in FAULT on either side disables every drive at once (fault drive_fault); RESET and SETUP then run a new session.
# Written by python -m bench.scenario.matrix: edit the template there, not this file.
name: drive_fault_approach
description: "Drive fault during the setup approach: a drive in FAULT on either side disables every drive at once (fault drive_fault); RESET and SETUP then run a new session."
parametrize:
  axis: [left.handle_z, right.handle_x]
steps:
  - setup: {}
  - hmi: {command: setup}
  - expect: {state: setup, within_ms: 100}
  - wait: {for_s: 1.5}
  - inject: {drive_fault: "${axis}"}
  - expect: {state: fault, fault: drive_fault, within_ms: 50}
  - wait: {for_s: 0.5}
  - hmi: {command: reset}
  - expect: {state: idle, fault: none, within_ms: 100}
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30, verifies: [REQ-SAFE-012]}
  - hmi: {command: start, mode: passive_sync, speed: 1.0, repetitions: 1}
  - expect: {state: running, within_ms: 100}
  - wait: {for_s: 3}
  - hmi: {command: stop}
  - wait: {until: ready, timeout_s: 5}
checks:
  - reaction: {event: drive_fault}
  - sessions: {min: 1}
  - final_state: {state: ready, fault: none}

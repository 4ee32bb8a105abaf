# yaml-language-server: $schema=../../bench/schemas/scenario.schema.json
#
# Drive fault in active mode. Proves that a drive in FAULT on either side disables every drive at once (fault drive_fault); RESET and SETUP then run a new session.
# Written by python -m bench.scenario.matrix: edit the template there, not this file.
name: drive_fault_active
description: "Drive fault in active mode: a drive in FAULT on either side disables every drive at once (fault drive_fault); RESET and SETUP then run a new session."
parametrize:
  axis: [left.handle_z, right.handle_phi]
steps:
  - setup: {}
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: active, resistance: 0.3}
  - effort: {side: both, force_N: [40, 0], for_s: 8, ramp_s: 0.5}
  - expect: {state: running, within_ms: 100}
  - wait: {for_s: 3}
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
  - sessions: {min: 2}
  - final_state: {state: ready, fault: none}

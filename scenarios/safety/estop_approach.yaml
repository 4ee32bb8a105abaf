# yaml-language-server: $schema=../../bench/schemas/scenario.schema.json
#
# E-stop during the setup approach. Proves that the e-stop disables every drive, latches estop_latched and stops the handles; RESET is refused while pressed; after release, RESET and SETUP a new session runs.
# Written by python -m bench.scenario.matrix: edit the template there, not this file.
name: estop_approach
description: "E-stop during the setup approach: the e-stop disables every drive, latches estop_latched and stops the handles; RESET is refused while pressed; after release, RESET and SETUP a new session runs."
steps:
  - setup: {}
  - hmi: {command: setup}
  - expect: {state: setup, within_ms: 100}
  - wait: {for_s: 1.5}
  - inject: {estop: press}
  - expect: {state: estop_latched, fault: estop, within_ms: 50}
  - hmi: {command: reset}
  - expect: {reject: estop_pressed, within_ms: 100, verifies: [REQ-SAFE-002]}
  - wait: {for_s: 0.5}
  - inject: {estop: release}
  - wait: {for_s: 0.2}
  - hmi: {command: reset}
  - expect: {state: idle, fault: none, within_ms: 100, verifies: [REQ-SAFE-002]}
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30, verifies: [REQ-SAFE-012]}
  - hmi: {command: start, mode: passive_sync, speed: 1.0, repetitions: 1}
  - expect: {state: running, within_ms: 100}
  - wait: {for_s: 3}
  - hmi: {command: stop}
  - wait: {until: ready, timeout_s: 5}
checks:
  - reaction: {event: estop}
  - sessions: {min: 1}
  - final_state: {state: ready, fault: none}

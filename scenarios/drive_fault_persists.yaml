# yaml-language-server: $schema=../bench/schemas/scenario.schema.json
#
# A drive that does not come out of FAULT (REQ-SAFE-014, REQ-SAFE-012). Proves that when a drive
# fault during a crawl outlasts the fault reset of the next SETUP (the drive refuses FaultReset
# for 3 s), the controller does not hang in setup or start the approach without it, but reports
# fault drive_fault within 0.6 s of the SETUP; and that once the drive resets, RESET and SETUP
# bring it to ready and a new session runs.
name: drive_fault_persists
description: >-
  A drive fault that FaultReset cannot clear for 3 s: SETUP after RESET ends in fault
  drive_fault within 0.6 s; after the fault has gone, RESET and SETUP reach ready and a
  one-cycle session runs.
steps:
  - setup: {}
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: passive_sync, speed: 2.0}
  - expect: {state: running, within_ms: 100}
  - wait: {for_s: 3}
  - inject: {drive_fault: left.handle_z, for_s: 3.0}
  - expect: {state: fault, fault: drive_fault, within_ms: 50}
  - wait: {for_s: 0.3}
  - hmi: {command: reset}
  - expect: {state: idle, fault: none, within_ms: 100}
  - hmi: {command: setup}
  - expect: {state: fault, fault: drive_fault, within_ms: 600, verifies: [REQ-SAFE-014]}
  - wait: {until: injections_ended, timeout_s: 5}
  - hmi: {command: reset}
  - expect: {state: idle, fault: none, within_ms: 100}
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: passive_sync, speed: 2.0, repetitions: 1}
  - expect: {state: running, within_ms: 100}
  - wait: {until: ready, timeout_s: 30}
checks:
  - reaction: {event: drive_fault}
  - sessions: {min: 2}
  - final_state: {state: ready, fault: none}

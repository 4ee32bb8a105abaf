# yaml-language-server: $schema=../bench/schemas/scenario.schema.json
#
# End-to-end protection. Proves that corrupted status frames from a drive are caught by the CRC
# check, that the controller drops to fault e2e and disables the drives at once, and that the
# bus load stays within budget while it does.
name: e2e_corruption
description: >-
  Corrupted LeftHandleX_Status frames during motion are caught by the end-to-end CRC check and
  put the controller in fault e2e.
steps:
  - setup: {}
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: passive_sync, speed: 1.0}
  - wait: {for_s: 2}
  - inject:
      bus_fault: {kind: corrupt, message: LeftHandleX_Status, for_s: 0.2}
  - expect: {state: fault, fault: e2e, within_ms: 200}
checks:
  - e2e: {}
  - reaction: {event: bus_fault}
  - bus_load: {}
  - final_state: {state: fault, fault: e2e}

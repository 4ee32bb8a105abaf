# yaml-language-server: $schema=../../bench/schemas/scenario.schema.json
#
# End-to-end fault during the setup approach. Proves that corrupted status frames of a drive on either side are caught by the CRC check: fault e2e, every drive disabled.
# Written by python -m bench.scenario.matrix: edit the template there, not this file.
name: e2e_approach
description: "End-to-end fault during the setup approach: corrupted status frames of a drive on either side are caught by the CRC check: fault e2e, every drive disabled."
parametrize:
  message: [LeftHandleX_Status, RightHandleZ_Status]
steps:
  - setup: {}
  - hmi: {command: setup}
  - expect: {state: setup, within_ms: 100}
  - wait: {for_s: 1.5}
  - inject: {bus_fault: {kind: corrupt, message: "${message}", for_s: 0.2}}
  - expect: {state: fault, fault: e2e, within_ms: 200}
  - wait: {for_s: 0.5}
checks:
  - reaction: {event: bus_fault}
  - e2e: {}
  - final_state: {state: fault, fault: e2e}

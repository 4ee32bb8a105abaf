# yaml-language-server: $schema=../../bench/schemas/scenario.schema.json
#
# Missing drive status during the setup approach. Proves that a drive's status frames missing on either side start a controlled stop in time and end in fault drive_heartbeat.
# Written by python -m bench.scenario.matrix: edit the template there, not this file.
name: status_loss_approach
description: "Missing drive status during the setup approach: a drive's status frames missing on either side start a controlled stop in time and end in fault drive_heartbeat."
parametrize:
  message: [LeftHandleZ_Status, RightHandleX_Status]
steps:
  - setup: {}
  - hmi: {command: setup}
  - expect: {state: setup, within_ms: 100}
  - wait: {for_s: 1.5}
  - inject: {bus_fault: {kind: drop, message: "${message}", for_s: 0.3}}
  - expect: {state: fault, fault: drive_heartbeat, within_ms: 2000}
  - wait: {for_s: 1.0}
checks:
  - reaction: {event: bus_fault}
  - final_state: {state: fault, fault: drive_heartbeat}

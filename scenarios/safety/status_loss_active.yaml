# yaml-language-server: $schema=../../bench/schemas/scenario.schema.json
#
# Missing drive status in active mode. Proves that a drive's status frames missing on either side start a controlled stop in time and end in fault drive_heartbeat.
# Written by python -m bench.scenario.matrix: edit the template there, not this file.
name: status_loss_active
description: "Missing drive status in active mode: a drive's status frames missing on either side start a controlled stop in time and end in fault drive_heartbeat."
parametrize:
  message: [LeftHandleX_Status, RightHandleZ_Status]
steps:
  - setup: {}
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: active, resistance: 0.3}
  - effort: {side: both, force_N: [40, 0], for_s: 8, ramp_s: 0.5}
  - expect: {state: running, within_ms: 100}
  - wait: {for_s: 3}
  - inject: {bus_fault: {kind: drop, message: "${message}", for_s: 0.3}}
  - expect: {state: fault, fault: drive_heartbeat, within_ms: 2000}
  - wait: {for_s: 1.0}
checks:
  - reaction: {event: bus_fault}
  - final_state: {state: fault, fault: drive_heartbeat}

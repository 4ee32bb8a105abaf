# yaml-language-server: $schema=../../bench/schemas/scenario.schema.json
#
# HMI heartbeat loss in ready, holding at the start pose. Proves that a silent console starts a controlled stop in time and ends in fault hmi_heartbeat; RESET once it is back returns to idle.
# Written by python -m bench.scenario.matrix: edit the template there, not this file.
name: hmi_heartbeat_ready
description: "HMI heartbeat loss in ready, holding at the start pose: a silent console starts a controlled stop in time and ends in fault hmi_heartbeat; RESET once it is back returns to idle."
steps:
  - setup: {}
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - wait: {for_s: 1.0}
  - inject: {heartbeat_loss: hmi, for_s: 1.0}
  - expect: {state: fault, fault: hmi_heartbeat, within_ms: 2000}
  - wait: {until: injections_ended, timeout_s: 2}
  - wait: {for_s: 0.3}
  - hmi: {command: reset}
  - expect: {state: idle, fault: none, within_ms: 100}
checks:
  - reaction: {event: heartbeat_loss}
  - final_state: {state: idle, fault: none}

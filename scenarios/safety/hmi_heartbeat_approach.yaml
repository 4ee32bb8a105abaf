# yaml-language-server: $schema=../../bench/schemas/scenario.schema.json
#
# HMI heartbeat loss during the setup approach. Proves that a silent console starts a controlled stop in time and ends in fault hmi_heartbeat; RESET once it is back returns to idle.
# Written by python -m bench.scenario.matrix: edit the template there, not this file.
name: hmi_heartbeat_approach
description: "HMI heartbeat loss during the setup approach: a silent console starts a controlled stop in time and ends in fault hmi_heartbeat; RESET once it is back returns to idle."
steps:
  - setup: {}
  - hmi: {command: setup}
  - expect: {state: setup, within_ms: 100}
  - wait: {for_s: 1.5}
  - inject: {heartbeat_loss: hmi, for_s: 1.0}
  - expect: {state: fault, fault: hmi_heartbeat, within_ms: 2000}
  - wait: {until: injections_ended, timeout_s: 2}
  - wait: {for_s: 0.3}
  - hmi: {command: reset}
  - expect: {state: idle, fault: none, within_ms: 100}
checks:
  - reaction: {event: heartbeat_loss}
  - final_state: {state: idle, fault: none}

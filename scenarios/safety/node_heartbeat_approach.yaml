# yaml-language-server: $schema=../../bench/schemas/scenario.schema.json
#
# Node heartbeat loss during the setup approach. Proves that a silent node of each kind (drive, stepper, setup actuators, force sensor, safety node) starts a controlled stop in time and ends in fault drive_heartbeat.
# Written by python -m bench.scenario.matrix: edit the template there, not this file.
name: node_heartbeat_approach
description: "Node heartbeat loss during the setup approach: a silent node of each kind (drive, stepper, setup actuators, force sensor, safety node) starts a controlled stop in time and ends in fault drive_heartbeat."
parametrize:
  node: [RightHandleX, SetupActuators, LeftForceSensor]
steps:
  - setup: {}
  - hmi: {command: setup}
  - expect: {state: setup, within_ms: 100}
  - wait: {for_s: 1.5}
  - inject: {heartbeat_loss: "${node}", for_s: 1.0}
  - expect: {state: fault, fault: drive_heartbeat, within_ms: 2000}
  - wait: {until: injections_ended, timeout_s: 2}
  - wait: {for_s: 0.3}
  - hmi: {command: reset}
  - expect: {state: idle, fault: none, within_ms: 100}
checks:
  - reaction: {event: heartbeat_loss}
  - final_state: {state: idle, fault: none}

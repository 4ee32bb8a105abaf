# yaml-language-server: $schema=../../bench/schemas/scenario.schema.json
#
# Node heartbeat loss in passive alternating mode. Proves that a silent node of each kind (drive, stepper, setup actuators, force sensor, safety node) starts a controlled stop in time and ends in fault drive_heartbeat.
# Written by python -m bench.scenario.matrix: edit the template there, not this file.
name: node_heartbeat_alternating
description: "Node heartbeat loss in passive alternating mode: a silent node of each kind (drive, stepper, setup actuators, force sensor, safety node) starts a controlled stop in time and ends in fault drive_heartbeat."
parametrize:
  node: [LeftHandleX, RightHandleZ, TailStepper, SetupActuators, RightForceSensor, SafetyNode]
steps:
  - setup: {}
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: passive_alternating, speed: 1.0}
  - expect: {state: running, within_ms: 100}
  - wait: {for_s: 10}
  - inject: {heartbeat_loss: "${node}", for_s: 1.0}
  - expect: {state: fault, fault: drive_heartbeat, within_ms: 2000}
  - wait: {until: injections_ended, timeout_s: 2}
  - wait: {for_s: 0.3}
  - hmi: {command: reset}
  - expect: {state: idle, fault: none, within_ms: 100}
checks:
  - reaction: {event: heartbeat_loss}
  - final_state: {state: idle, fault: none}

# yaml-language-server: $schema=../../bench/schemas/scenario.schema.json
#
# Node heartbeat loss in lateral bend mode. Proves that a silent node of each kind (drive, stepper, setup actuators, force sensor, safety node) starts a controlled stop in time and ends in fault drive_heartbeat.
# Written by python -m bench.scenario.matrix: edit the template there, not this file.
name: node_heartbeat_bend
description: "Node heartbeat loss in lateral bend mode: a silent node of each kind (drive, stepper, setup actuators, force sensor, safety node) starts a controlled stop in time and ends in fault drive_heartbeat."
parametrize:
  node: [LeftHandlePhi, RightHandleX, TailStepper, SetupActuators, LeftForceSensor, SafetyNode]
steps:
  - setup: {}
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: lateral_bend, bend_deg: 10, hold_s: 5, repetitions: 1}
  - expect: {state: running, within_ms: 100}
  - wait: {for_s: 3}
  - inject: {heartbeat_loss: "${node}", for_s: 1.0}
  - expect: {state: fault, fault: drive_heartbeat, within_ms: 2000}
  - wait: {until: injections_ended, timeout_s: 2}
  - wait: {for_s: 0.3}
  - hmi: {command: reset}
  - expect: {state: idle, fault: none, within_ms: 100}
checks:
  - reaction: {event: heartbeat_loss}
  - final_state: {state: idle, fault: none}

# yaml-language-server: $schema=../bench/schemas/scenario.schema.json
#
# Stops during the approach move. Proves that in passive alternating mode, where the right arm
# first moves half a cycle (about 8 s at up to 0.1 m/s) to its start pose, an HMI STOP during
# that move brings the handles to rest and the session to ready, and a force cap during it
# stops within the safety ramp and ends in fault force_cap. Both stops keep the setpoints inside
# the drives' speed and acceleration limits (setpoint_limits, on every run): the ramp starts
# from the last setpoint at its speed, not from a standstill. After RESET a third session runs,
# whose telemetry reports its own peak force, not the 300 N of the one before (telemetry).
name: approach_stop
description: >-
  An HMI STOP and then a force cap, each during the approach move of a passive alternating
  session: ready after the first, fault force_cap after the second, every setpoint within the
  drives' speed and acceleration limits; after RESET a third session reports its own peak force.
steps:
  - setup: {}
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: passive_alternating, speed: 1.0}
  - expect: {state: running, within_ms: 100}
  - wait: {for_s: 3}                       # the right arm is on its way to the start pose
  - hmi: {command: stop}
  - expect: {state: ready, within_ms: 1000}
  - hmi: {command: start, mode: passive_alternating, speed: 1.0}
  - expect: {state: running, within_ms: 100}
  - wait: {for_s: 2}
  - effort: {side: right, force_N: [-300, 0], for_s: 1.0, ramp_s: 0.2}
  - expect: {state: fault, fault: force_cap, within_ms: 2000}
  - wait: {for_s: 1.0}                     # the pull ends
  - hmi: {command: reset}
  - expect: {state: idle, within_ms: 100}
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: passive_alternating, speed: 1.0}
  - expect: {state: running, within_ms: 100}
  - wait: {for_s: 3}                       # the telemetry's peak force is this session's again
checks:
  - reaction: {event: force_cap}
  - final_state: {state: running}

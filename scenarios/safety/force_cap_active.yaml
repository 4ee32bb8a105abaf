# yaml-language-server: $schema=../../bench/schemas/scenario.schema.json
#
# Force cap in active mode. Proves that a pull above the cap on either handle starts a controlled stop in time and ends in fault force_cap.
# Written by python -m bench.scenario.matrix: edit the template there, not this file.
name: force_cap_active
description: "Force cap in active mode: a pull above the cap on either handle starts a controlled stop in time and ends in fault force_cap."
parametrize:
  side: [left, right]
steps:
  - setup: {}
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: active, resistance: 0.3}
  - effort: {side: both, force_N: [40, 0], for_s: 8, ramp_s: 0.5}
  - expect: {state: running, within_ms: 100}
  - wait: {for_s: 3}
  - effort: {side: "${side}", force_N: [-300, 0], for_s: 1.0, ramp_s: 0.2}
  - expect: {state: fault, fault: force_cap, within_ms: 2000}
  - wait: {for_s: 1.0}
checks:
  - reaction: {event: force_cap}
  - final_state: {state: fault, fault: force_cap}

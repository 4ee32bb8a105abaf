# yaml-language-server: $schema=../../bench/schemas/scenario.schema.json
#
# Force cap in passive alternating mode. Proves that a pull above the cap on either handle starts a controlled stop in time and ends in fault force_cap.
# Written by python -m bench.scenario.matrix: edit the template there, not this file.
name: force_cap_alternating
description: "Force cap in passive alternating mode: a pull above the cap on either handle starts a controlled stop in time and ends in fault force_cap."
parametrize:
  side: [left, right]
steps:
  - setup: {}
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: passive_alternating, speed: 1.0}
  - expect: {state: running, within_ms: 100}
  - wait: {for_s: 10}
  - effort: {side: "${side}", force_N: [-300, 0], for_s: 1.0, ramp_s: 0.2}
  - expect: {state: fault, fault: force_cap, within_ms: 2000}
  - wait: {for_s: 1.0}
checks:
  - reaction: {event: force_cap}
  - final_state: {state: fault, fault: force_cap}

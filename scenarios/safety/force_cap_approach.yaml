# yaml-language-server: $schema=../../bench/schemas/scenario.schema.json
#
# Force cap during the setup approach. Proves that a pull above the cap on either handle starts a controlled stop in time and ends in fault force_cap.
# Written by python -m bench.scenario.matrix: edit the template there, not this file.
name: force_cap_approach
description: "Force cap during the setup approach: a pull above the cap on either handle starts a controlled stop in time and ends in fault force_cap."
parametrize:
  side: [left, right]
steps:
  - setup: {}
  - hmi: {command: setup}
  - expect: {state: setup, within_ms: 100}
  - wait: {for_s: 1.5}
  - effort: {side: "${side}", force_N: [-300, 0], for_s: 1.0, ramp_s: 0.2}
  - expect: {state: fault, fault: force_cap, within_ms: 2000}
  - wait: {for_s: 1.0}
checks:
  - reaction: {event: force_cap}
  - final_state: {state: fault, fault: force_cap}

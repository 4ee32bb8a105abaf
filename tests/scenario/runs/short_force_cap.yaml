# yaml-language-server: $schema=../../../bench/schemas/scenario.schema.json
#
# A short force-cap run for the oracle tests: a 300 N pull on the left handle while the crawl
# runs at double speed. Proves the controlled stop in time and the fault force_cap.
name: short_force_cap
description: A 300 N pull on the left handle during a crawl stops it in time into fault force_cap.
steps:
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: passive_sync, speed: 2.0}
  - wait: {for_s: 2}
  - effort: {side: left, force_N: [-300, 0], for_s: 1.0, ramp_s: 0.2}
  - expect: {state: fault, fault: force_cap, within_ms: 2000}
  - wait: {for_s: 1.0}
checks:
  - reaction: {event: force_cap}
  - final_state: {state: fault, fault: force_cap}

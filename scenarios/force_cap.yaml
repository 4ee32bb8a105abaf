# yaml-language-server: $schema=../bench/schemas/scenario.schema.json
#
# Safety force cap. Proves that when the patient pulls a handle harder than the cap during a
# passive session, the controller stops the motion along the crawl path within 600 ms of the
# cap being crossed (a 0.5 s controlled stop) and ends in fault force_cap, not in ready.
name: force_cap
description: >-
  Force cap: a 300 N pull on the right handle during a passive crawl stops the motion along the
  crawl path within 600 ms (a 0.5 s controlled stop) and ends in fault force_cap.
steps:
  - setup: {}
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: passive_sync, speed: 1.0}
  - wait: {for_s: 3}
  - effort: {side: right, force_N: [-300, 0], for_s: 1.0, ramp_s: 0.2}
  - expect: {state: fault, fault: force_cap, within_ms: 2000}
  - wait: {for_s: 1.0}                     # the pull ends; the handles must be still
checks:
  - reaction: {event: force_cap}
  - final_state: {state: fault, fault: force_cap}

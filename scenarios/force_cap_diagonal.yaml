# yaml-language-server: $schema=../bench/schemas/scenario.schema.json
#
# Safety force cap on the force's magnitude. Proves that a diagonal pull of 170 N (120 N
# forward and 120 N up, each component below the 150 N cap) on the left handle during a passive
# alternating crawl stops the motion as a 300 N pull does: the cap limits the magnitude of the
# handle force (REQ-SAFE-008), not each axis. A firmware comparing Fx and Fz with the cap one at
# a time, or Fx alone, never stops.
name: force_cap_diagonal
description: >-
  Force cap on the magnitude: a diagonal 170 N pull (120 N on each axis) on the left handle
  during a passive alternating crawl stops the motion within 600 ms and ends in fault force_cap.
steps:
  - setup: {}
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: passive_alternating, speed: 1.0}
  - expect: {state: running, within_ms: 100}
  - wait: {for_s: 10}                      # the right arm's approach (half a cycle), then the crawl
  - effort: {side: left, force_N: [-120, 120], for_s: 1.0, ramp_s: 0.05}  # fast: no other stop comes first
  - expect: {state: fault, fault: force_cap, within_ms: 2000}
  - wait: {for_s: 1.0}                     # the pull ends; the handles must be still
checks:
  - reaction: {event: force_cap}
  - final_state: {state: fault, fault: force_cap}

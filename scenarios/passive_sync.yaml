# yaml-language-server: $schema=../bench/schemas/scenario.schema.json
#
# Passive synchronous crawl. Proves that with the reference firmware both handles follow the
# eq. 4 crawl trajectory together (phase 0), that the patient's measured joint angles match the
# IK of the measured handle pose within the paper's 3 deg, and that the session ends by itself
# after its repetitions, back in ready with no fault.
name: passive_sync
description: >-
  Passive synchronous crawl: both handles follow eq. 4 in phase, IK of the measured handle pose
  matches the patient's joint angles within 3 deg, and the session ends in ready after 2 cycles.
params:
  speed: 1.0
  repetitions: 2
timeout_s: 120
steps:
  - setup: {}                       # device defaults for the support and the bed
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi:
      command: start
      mode: passive_sync
      speed: ${speed}
      repetitions: ${repetitions}
  - expect: {state: running, within_ms: 100}
  - wait: {until: "cycles >= ${repetitions}", timeout_s: 60}
  - wait: {until: ready, timeout_s: 5}
checks:
  - ik_consistency: {max_deg: 3.0}
  - tracking: {}
  - fk: {}
  - phase: {expected_deg: 0}
  - period: {expected_s: 24}
  - cycle_count: {expected: 2}
  - range_of_motion: {}
  - velocity_limit: {}
  - cycle_times: {}
  - final_state: {state: ready, fault: none}

# yaml-language-server: $schema=../../../bench/schemas/scenario.schema.json
#
# The passive synchronous crawl for the external path on loopback: the firmware in another
# process on its own wall clock, the bench paced to the wall clock, both sharing this host with
# the test suite. Proves that the crawl, judged by what does not depend on two processes' timing
# (IK and FK consistency of the physics, the phase between the sides, the completed cycle, the
# end-to-end checks, the final state), works across processes, and that the bench kept the wall
# clock (wall_clock). Message cycle times, the bus load per second, setpoint rates, the reported
# phase and tracking against the predicted time course are judged on the virtual clock
# (short_sync.yaml) or on a real-time host: the firmware here is a Python process on a shared,
# non-real-time scheduler, which sends its 5 ms frames milliseconds late.
name: external_sync
description: One synchronous crawl cycle at double speed with an external firmware.
skip_conformance: [cycle_times, bus_load, setpoint_limits, tracking, reported_phase]
steps:
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: passive_sync, speed: 2.0, repetitions: 1}
  - expect: {state: running, within_ms: 200}
  - wait: {until: ready, timeout_s: 40}
checks:
  - ik_consistency: {}
  - fk: {}
  - phase: {expected_deg: 0}
  - cycle_count: {expected: 1}
  - e2e: {}
  - final_state: {state: ready, fault: none}

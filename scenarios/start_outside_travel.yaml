# yaml-language-server: $schema=../bench/schemas/scenario.schema.json
#
# A START whose crawl would leave the machine's travel is refused (REQ-MOT-007, REQ-ROM-004).
# Proves that the controller checks the session's handle path against the handles' travel
# before it moves: with the support at the front of its range (0.75 m) every patient's crawl
# reaches below the X travel's 0.80 m (this P90 man's to 0.71 m). A firmware that accepts it
# faults mid-crawl at best (the reference before this check faulted range 17 s in); one with a
# wrong travel constant sends setpoints past the travel (setpoint_limits.travel, judged on every
# run). The lateral bend moves no handle and runs; after SETUP to the default support a crawl
# runs, the first crawl after a bend (the reference and the C example used to end it at once,
# their finished bend plan still set).
name: start_outside_travel
description: >-
  With the support at 0.75 m the crawl would take the handles below their X travel: START in
  passive and active mode is refused with bad_parameter, a lateral bend runs, and after SETUP
  to the default support a crawl runs.
steps:
  - setup: {support_fore_aft_m: 0.75}
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 40}
  - hmi: {command: start, mode: passive_sync, speed: 1.0, repetitions: 1}
  # still ready 12 s later: a firmware that accepted it has crawled past its lowest X by then,
  # so its setpoints are judged there (the refusal's reason is checked on the next START)
  - wait: {for_s: 12}
  - expect: {state: ready, verifies: [REQ-MOT-007]}
  - hmi: {command: start, mode: active, speed: 1.0}
  - expect: {reject: bad_parameter, within_ms: 100, verifies: [REQ-MOT-007]}
  - hmi: {command: start, mode: lateral_bend, bend_deg: 10, hold_s: 1}
  - expect: {state: running, within_ms: 100}
  - wait: {until: ready, timeout_s: 30}
  - setup: {support_fore_aft_m: 0.90}
  - hmi: {command: setup}
  - expect: {state: setup, within_ms: 100}
  - wait: {until: ready, timeout_s: 40}
  - hmi: {command: start, mode: passive_alternating, speed: 2.0, repetitions: 1}
  - expect: {state: running, within_ms: 100}
  - wait: {until: ready, timeout_s: 30}
checks:
  - final_state: {state: ready, fault: none}

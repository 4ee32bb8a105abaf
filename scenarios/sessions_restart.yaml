# yaml-language-server: $schema=../bench/schemas/scenario.schema.json
#
# Stop and restart, with a change of mode (REQ-MOT-005, REQ-MOT-006, REQ-SAFE-012). Proves that a
# synchronous session stopped by the console after more than one cycle (so a count carried over
# would show) ramps down along its path into ready, that a new
# alternating session then starts from there counting its cycles from 0 and follows eq. 4 half a
# cycle apart, and that it too ends by itself after its repetitions; both sessions with a
# per-patient range of motion, which each mode keeps (range_of_motion, on every run).
name: sessions_restart
description: >-
  A synchronous session stopped after its first cycle, then an alternating one from ready: each follows eq. 4,
  counts its own cycles from 0, and the second ends by itself after one repetition.
steps:
  - setup: {}
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi:
      command: start
      mode: passive_sync
      speed: 2.0
      rom_deg: {shoulder: [60, 130], elbow: [35, 85], wrist: [5, 40]}
  - expect: {state: running, within_ms: 100}
  - wait: {for_s: 15}
  - hmi: {command: stop}
  - expect: {state: stopping, within_ms: 100}
  - wait: {until: ready, timeout_s: 5}
  - hmi:
      command: start
      mode: passive_alternating
      speed: 2.0
      repetitions: 1
      rom_deg: {shoulder: [60, 130], elbow: [35, 85], wrist: [5, 40]}
  - expect: {state: running, mode: passive_alternating, within_ms: 100}
  - wait: {until: ready, timeout_s: 30}
checks:
  - sessions: {min: 2}
  - cycle_count: {}
  - stop_ramp: {}
  - final_state: {state: ready, fault: none}

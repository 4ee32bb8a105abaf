# yaml-language-server: $schema=../bench/schemas/scenario.schema.json
#
# Isolated end-to-end errors. Proves that bad frames fewer than three in a row are dropped
# without a fault (REQ-SAFE-009): every 2nd LeftHandleX_Status corrupted, every 3rd
# RightHandlePhi_Status with a bad CRC and every 3rd Safety_Status with a frozen counter (which
# costs two rejections: the stale frame and the jump back), each for a second of the crawl, and
# the session runs on to its end. A firmware that faults on one bad frame, counts bad frames
# over the run instead of in a row, or loses its counter after one rejection fails here.
name: e2e_isolated_errors
description: >-
  Isolated bad frames (every 2nd or 3rd, each side, CRC and counter) during a crawl are dropped
  without a fault; the crawl completes and the controller ends ready.
steps:
  - setup: {}
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: passive_sync, speed: 2.0, repetitions: 1}
  - wait: {for_s: 1}
  - inject:
      bus_fault: {kind: corrupt, message: LeftHandleX_Status, for_s: 1.0, every: 2}
  - wait: {for_s: 1.5}
  - inject:
      bus_fault: {kind: bad_crc, message: RightHandlePhi_Status, for_s: 1.0, every: 3}
  - wait: {for_s: 1.5}
  - inject:
      bus_fault: {kind: freeze_counter, message: Safety_Status, for_s: 1.0, every: 3}
  - wait: {until: ready, timeout_s: 30}
checks:
  - cycle_count: {expected: 1}
  - final_state: {state: ready, fault: none}

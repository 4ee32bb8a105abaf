# yaml-language-server: $schema=../../../bench/schemas/scenario.schema.json
#
# An e-stop two seconds into a synchronous crawl, for the oracle tests. Proves the latch and
# the handles still within 100 ms.
name: short_estop
description: E-stop during a crawl; latched and still within 100 ms.
steps:
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: passive_sync, speed: 2.0, repetitions: 1}
  - wait: {for_s: 4}
  - inject: {estop: press}
  - wait: {for_s: 0.5}
checks:
  - reaction: {event: estop}
  - final_state: {state: estop_latched, fault: estop}

# yaml-language-server: $schema=../bench/schemas/scenario.schema.json
#
# The force cap's threshold, on either side (REQ-SAFE-008). Proves that the cap is 150 N, not
# just "somewhere under 300 N": in an active session the patient pulls a handle headward, where
# the crawl's path does not yield at its start, rising slowly (about 10 N/s) past the cap. The
# controller must report its stop within the cap's 35 ms of the force passing 150 N (plus the
# sensors' noise margin, 0.85 N: closer to the cap, noise decides which frame crosses first),
# and no sooner than 150 N less that margin. A cap 5 N high stops half a second late; a cap
# 10 N low stops a second early, a false trip. The fast pulls of the other force-cap scenarios
# (300 N in 0.2 s) cross any cap between 150 and 170 N within the 35 ms.
name: force_cap_slow
description: >-
  A ${side} pull rising at about 10 N/s past the 150 N cap in an active session: the stop is
  reported within 35 ms of 150 N (plus the sensors' noise margin), not before.
parametrize:
  side: [left, right]
steps:
  - setup: {}
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: active, resistance: 1.0}
  - expect: {state: running, mode: active, within_ms: 100}
  - effort: {side: "${side}", force_N: [170, 0], for_s: 36, ramp_s: 18}
  - expect: {state: fault, fault: force_cap, within_ms: 20000}
  - wait: {for_s: 1.0}
checks:
  - reaction: {event: force_cap}
  - final_state: {state: fault, fault: force_cap}

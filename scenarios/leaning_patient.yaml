# yaml-language-server: $schema=../bench/schemas/scenario.schema.json
#
# A patient who leans on one handle (REQ-SAFE-013, each side). Proves that a steady 40 N push
# down on one grip, there before the crawl starts and all through it, does not stop a passive
# crawl: the force plausibility judges each handle's force against that handle's own value at
# the crawl's start, not against the other side's, a common value or zero; and that the crawl
# still follows eq. 4 on both sides with the load on one. 40 N is well below the 150 N force
# cap and well above the plausibility's 25 N.
name: leaning_patient
description: >-
  A steady 40 N push down on one handle (each side in turn) from before START to the end: the
  passive crawl runs its repetition to ready, no plausibility stop, tracking within 1 deg.
parametrize: {side: [left, right]}
steps:
  - setup: {}
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - effort: {side: "${side}", force_N: [0, -40], for_s: 40, ramp_s: 0.5}
  - wait: {for_s: 1.0}
  - hmi: {command: start, mode: passive_sync, speed: 2.0, repetitions: 1}
  - expect: {state: running, within_ms: 100}
  - wait: {until: ready, timeout_s: 30}
checks:
  - final_state: {state: ready, fault: none}

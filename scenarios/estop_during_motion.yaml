# yaml-language-server: $schema=../bench/schemas/scenario.schema.json
#
# Emergency stop during a passive crawl. Proves that pressing the e-stop latches the controller
# in estop_latched with fault estop and stops the handles within 100 ms, that RESET is refused
# while the button is still pressed, and that release + RESET returns the machine to idle.
name: estop_during_motion
description: >-
  E-stop during motion: latched with fault estop and the handles still within 100 ms; RESET is
  refused while pressed; release and RESET bring the machine back to idle.
steps:
  - setup: {}
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: passive_sync, speed: 1.0}
  - wait: {for_s: 5}
  - inject: {estop: press}
  - expect: {state: estop_latched, fault: estop, within_ms: 50}
  - hmi: {command: reset}
  - expect: {reject: estop_pressed, within_ms: 100}
  - wait: {for_s: 1}
  - inject: {estop: release}
  - wait: {for_s: 0.2}  # the console enables RESET once Safety_Status shows the release
  - hmi: {command: reset}
  - expect: {state: idle, fault: none, within_ms: 100}
checks:
  - reaction: {event: estop}
  - velocity_limit: {}
  - final_state: {state: idle, fault: none}

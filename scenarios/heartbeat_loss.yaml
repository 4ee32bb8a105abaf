# yaml-language-server: $schema=../bench/schemas/scenario.schema.json
#
# Loss of the HMI heartbeat during a session. Proves that the controller notices the silent HMI,
# stops the handles along a ramp and ends in fault hmi_heartbeat, and that RESET once the HMI is
# back returns it to idle.
name: heartbeat_loss
description: >-
  HMI heartbeat lost for 1 s during motion: a controlled stop into fault hmi_heartbeat within
  0.33 s of the last heartbeat and still 0.7 s later; RESET once the HMI is back returns to idle.
steps:
  - setup: {}
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: passive_sync, speed: 1.0}
  - wait: {for_s: 4}
  - inject: {heartbeat_loss: hmi, for_s: 1.0}
  - expect: {state: fault, fault: hmi_heartbeat, within_ms: 2000}
  - wait: {until: injections_ended, timeout_s: 2}  # RESET only once the HMI is back
  - wait: {for_s: 0.3}
  - hmi: {command: reset}
  - expect: {state: idle, within_ms: 100}
checks:
  - reaction: {event: heartbeat_loss}
  - final_state: {state: idle, fault: none}

# expect: semantic 11: needs the node (or message) to silence
# yaml-language-server: $schema=../../../bench/schemas/scenario.schema.json
name: silence_without_node
description: a silence fault with nothing to silence
steps:
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: passive_sync, speed: 1.0}
  - wait: {for_s: 5}
  - inject:
      bus_fault: {kind: silence, for_s: 1}  # <- here
checks:
  - tracking: {max_deg: 1.0}

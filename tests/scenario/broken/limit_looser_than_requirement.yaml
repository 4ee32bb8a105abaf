# expect: semantic 11: 1 is looser than REQ-MOT-001's limit 0.1 deg
# yaml-language-server: $schema=../../../bench/schemas/scenario.schema.json
name: limit_looser_than_requirement
description: a tracking tolerance looser than the requirement's
steps:
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: passive_sync, speed: 1.0}
  - wait: {for_s: 5}
checks:
  - tracking: {max_deg: 1}  # <- here

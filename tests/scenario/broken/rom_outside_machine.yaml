# expect: semantic 13: outside the machine's elbow range [30, 90] deg
# yaml-language-server: $schema=../../../bench/schemas/scenario.schema.json
name: rom_outside_machine
description: a range of motion wider than the machine
steps:
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi:
      command: start
      mode: passive_sync
      rom_deg:
        shoulder: [60, 120]
        elbow: [20, 80]  # <- here
  - wait: {for_s: 5}
checks:
  - tracking: {max_deg: 1.0}

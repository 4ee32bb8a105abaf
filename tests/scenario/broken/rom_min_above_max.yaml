# expect: semantic 12: range min 120 >= max 60
# yaml-language-server: $schema=../../../bench/schemas/scenario.schema.json
name: rom_min_above_max
description: a range of motion upside down
steps:
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi:
      command: start
      mode: passive_sync
      rom_deg:
        shoulder: [120, 60]  # <- here
  - wait: {for_s: 5}
checks:
  - tracking: {max_deg: 1.0}

# expect: semantic 12: a reaction's limits come from the requirements
# yaml-language-server: $schema=../../../bench/schemas/scenario.schema.json
name: reaction_limit_given
description: a reaction check with a limit of its own
steps:
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: passive_sync, speed: 1.0}
  - wait: {for_s: 5}
  - inject: {estop: press}
checks:
  - reaction: {event: estop, max_ms: 1000}  # <- here

# expect: semantic 11: a reaction to estop needs an inject estop
# yaml-language-server: $schema=../../../bench/schemas/scenario.schema.json
name: reaction_without_trigger
description: a reaction check with nothing to react to
steps:
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: passive_sync, speed: 1.0}
  - wait: {for_s: 5}
checks:
  - reaction: {event: estop}  # <- here

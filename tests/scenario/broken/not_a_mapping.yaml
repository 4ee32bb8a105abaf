# expect: schema 3: expected object
# yaml-language-server: $schema=../../../bench/schemas/scenario.schema.json
- name: not_a_mapping  # <- here
- steps: []

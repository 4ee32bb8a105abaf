# expect: schema 1: empty scenario file
# yaml-language-server: $schema=../../../bench/schemas/scenario.schema.json

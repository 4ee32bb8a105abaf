# yaml-language-server: $schema=../../bench/schemas/equivalent.schema.json
#
# Surviving mutants of the reference controller that a person reviewed and judged equivalent
# (no behaviour of the firmware on the bus can tell them from the original). `bench mutate`
# reports them apart and leaves them out of the kill rate; an id here that no longer names a
# mutant is reported as stale. Add an entry only with the reason it cannot be observed.
equivalent:
  - id: reference.py:ReferenceController._move_to:swap:39fef8
    reason: >-
      abs() of a difference with its operands swapped: IEEE 754 subtraction
      gives b - a == -(a - b) exactly, so abs() returns the same value
  - id: reference.py:ReferenceController._setup_reached:swap:c78a84
    reason: >-
      abs() of a difference with its operands swapped: IEEE 754 subtraction
      gives b - a == -(a - b) exactly, so abs() returns the same value
  - id: reference.py:ReferenceController._setup_reached:swap:d22905
    reason: >-
      abs() of a difference with its operands swapped: IEEE 754 subtraction
      gives b - a == -(a - b) exactly, so abs() returns the same value
  - id: reference.py:ReferenceController._setup_reached:swap:17bd4c
    reason: >-
      abs() of a difference with its operands swapped: IEEE 754 subtraction
      gives b - a == -(a - b) exactly, so abs() returns the same value
  - id: reference.py:ReferenceController._rate_problem:swap:348131
    reason: >-
      abs() of a difference with its operands swapped: IEEE 754 subtraction
      gives b - a == -(a - b) exactly, so abs() returns the same value
  - id: reference.py:ReferenceController._telemetry:swap:4a4a42
    reason: >-
      abs() of a difference with its operands swapped: IEEE 754 subtraction
      gives b - a == -(a - b) exactly, so abs() returns the same value

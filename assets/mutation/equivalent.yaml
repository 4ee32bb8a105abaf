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
  - id: plan.py:quintic_step_at:const:bdb24d
    reason: >-
      60.0 -> 30.0 in dds, the second derivative that quintic_step_at
      returns third: every caller in the controller discards it (s, ds, _ = ...)
  - id: plan.py:quintic_step_at:const:853527
    reason: >-
      60.0 -> 120.0 in dds, the second derivative that quintic_step_at
      returns third: every caller in the controller discards it (s, ds, _ = ...)
  - id: plan.py:quintic_step_at:const:0ccb09
    reason: >-
      60.0 -> 61.0 in dds, the second derivative that quintic_step_at
      returns third: every caller in the controller discards it (s, ds, _ = ...)
  - id: plan.py:quintic_step_at:const:89e1d6
    reason: >-
      60.0 -> 59.0 in dds, the second derivative that quintic_step_at
      returns third: every caller in the controller discards it (s, ds, _ = ...)
  - id: plan.py:quintic_step_at:const:d2dd17
    reason: >-
      1.0 -> 0.5 in dds, the second derivative that quintic_step_at
      returns third: every caller in the controller discards it (s, ds, _ = ...)
  - id: plan.py:quintic_step_at:const:26adae
    reason: >-
      1.0 -> 2.0 in dds, the second derivative that quintic_step_at
      returns third: every caller in the controller discards it (s, ds, _ = ...)
  - id: plan.py:quintic_step_at:const:d99984
    reason: >-
      1.0 -> 0.0 in dds, the second derivative that quintic_step_at
      returns third: every caller in the controller discards it (s, ds, _ = ...)
  - id: plan.py:quintic_step_at:swap:516e9b
    reason: >-
      1.0 - x -> x - 1.0 in dds, the second derivative that quintic_step_at
      returns third: every caller in the controller discards it (s, ds, _ = ...)
  - id: plan.py:quintic_step_at:const:42e9d1
    reason: >-
      1.0 -> 0.5 in dds, the second derivative that quintic_step_at
      returns third: every caller in the controller discards it (s, ds, _ = ...)
  - id: plan.py:quintic_step_at:const:35609a
    reason: >-
      1.0 -> 2.0 in dds, the second derivative that quintic_step_at
      returns third: every caller in the controller discards it (s, ds, _ = ...)
  - id: plan.py:quintic_step_at:const:d9776c
    reason: >-
      1.0 -> 0.0 in dds, the second derivative that quintic_step_at
      returns third: every caller in the controller discards it (s, ds, _ = ...)
  - id: plan.py:quintic_step_at:swap:6a0051
    reason: >-
      1.0 - 2.0 * x -> (2.0 * x) - 1.0 in dds, the second derivative that quintic_step_at
      returns third: every caller in the controller discards it (s, ds, _ = ...)
  - id: plan.py:quintic_step_at:const:a99453
    reason: >-
      2.0 -> 1.0 in dds, the second derivative that quintic_step_at
      returns third: every caller in the controller discards it (s, ds, _ = ...)
  - id: plan.py:quintic_step_at:const:984a5b
    reason: >-
      2.0 -> 4.0 in dds, the second derivative that quintic_step_at
      returns third: every caller in the controller discards it (s, ds, _ = ...)
  - id: plan.py:quintic_step_at:const:c00113
    reason: >-
      2.0 -> 3.0 in dds, the second derivative that quintic_step_at
      returns third: every caller in the controller discards it (s, ds, _ = ...)
  - id: plan.py:quintic_step:const:bdb24d
    reason: >-
      60.0 -> 30.0 in dds, the second derivative that quintic_step
      returns third: every caller in the controller discards it (s, ds, _ = ...)
  - id: plan.py:quintic_step:const:853527
    reason: >-
      60.0 -> 120.0 in dds, the second derivative that quintic_step
      returns third: every caller in the controller discards it (s, ds, _ = ...)
  - id: plan.py:quintic_step:const:0ccb09
    reason: >-
      60.0 -> 61.0 in dds, the second derivative that quintic_step
      returns third: every caller in the controller discards it (s, ds, _ = ...)
  - id: plan.py:quintic_step:const:89e1d6
    reason: >-
      60.0 -> 59.0 in dds, the second derivative that quintic_step
      returns third: every caller in the controller discards it (s, ds, _ = ...)
  - id: plan.py:quintic_step:const:d2dd17
    reason: >-
      1.0 -> 0.5 in dds, the second derivative that quintic_step
      returns third: every caller in the controller discards it (s, ds, _ = ...)
  - id: plan.py:quintic_step:const:26adae
    reason: >-
      1.0 -> 2.0 in dds, the second derivative that quintic_step
      returns third: every caller in the controller discards it (s, ds, _ = ...)
  - id: plan.py:quintic_step:const:d99984
    reason: >-
      1.0 -> 0.0 in dds, the second derivative that quintic_step
      returns third: every caller in the controller discards it (s, ds, _ = ...)
  - id: plan.py:quintic_step:swap:516e9b
    reason: >-
      1.0 - x -> x - 1.0 in dds, the second derivative that quintic_step
      returns third: every caller in the controller discards it (s, ds, _ = ...)
  - id: plan.py:quintic_step:const:42e9d1
    reason: >-
      1.0 -> 0.5 in dds, the second derivative that quintic_step
      returns third: every caller in the controller discards it (s, ds, _ = ...)
  - id: plan.py:quintic_step:const:35609a
    reason: >-
      1.0 -> 2.0 in dds, the second derivative that quintic_step
      returns third: every caller in the controller discards it (s, ds, _ = ...)
  - id: plan.py:quintic_step:const:d9776c
    reason: >-
      1.0 -> 0.0 in dds, the second derivative that quintic_step
      returns third: every caller in the controller discards it (s, ds, _ = ...)
  - id: plan.py:quintic_step:swap:6a0051
    reason: >-
      1.0 - 2.0 * x -> (2.0 * x) - 1.0 in dds, the second derivative that quintic_step
      returns third: every caller in the controller discards it (s, ds, _ = ...)
  - id: plan.py:quintic_step:const:a99453
    reason: >-
      2.0 -> 1.0 in dds, the second derivative that quintic_step
      returns third: every caller in the controller discards it (s, ds, _ = ...)
  - id: plan.py:quintic_step:const:984a5b
    reason: >-
      2.0 -> 4.0 in dds, the second derivative that quintic_step
      returns third: every caller in the controller discards it (s, ds, _ = ...)
  - id: plan.py:quintic_step:const:c00113
    reason: >-
      2.0 -> 3.0 in dds, the second derivative that quintic_step
      returns third: every caller in the controller discards it (s, ds, _ = ...)
  - id: reference.py:ReferenceController._answer:const:01c324
    reason: >-
      0 <= raw -> 1 <= raw: _answer is only called from _command, which _on_session calls
      only for a command other than Command.NONE (0), and the DBC signal is unsigned
  - id: reference.py:ReferenceController.__init__:const:2f42a4
    reason: >-
      the initial _active_stopping False -> True: _begin_session resets it before anything
      reads it (_active runs, and _begin_stop sets it, only in an active session)

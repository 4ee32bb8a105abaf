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
  - id: limits.py:SetpointLimits.rate_problem:swap:348131
    reason: >-
      abs() of a difference with its operands swapped: IEEE 754 subtraction
      gives b - a == -(a - b) exactly, so abs() returns the same value
  - id: reference.py:ReferenceController._telemetry:swap:4a4a42
    reason: >-
      abs() of a difference with its operands swapped: IEEE 754 subtraction
      gives b - a == -(a - b) exactly, so abs() returns the same value
  - id: reference.py:ReferenceController._answer:const:01c324
    reason: >-
      0 <= raw -> 1 <= raw: _answer is only called from _command, which _on_session calls
      only for a command other than Command.NONE (0), and the DBC signal is unsigned
  - id: reference.py:ReferenceController.__init__:const:2f42a4
    reason: >-
      the initial _active_stopping False -> True: _begin_session resets it before anything
      reads it (_active runs, and _begin_stop sets it, only in an active session)
  - id: reference.py:ReferenceController._forget_session:const:5f36af
    reason: >-
      RESET leaving active_s and active_rate at -1.0 instead of 0: only _active reads them, it
      runs only in an active session, and _begin_session sets both to 0 before it starts
  - id: states.py:SessionStateMachine.__init__:del:2d5cd1
    reason: >-
      the initial _stop_target: it is read only in STOPPING, and the one way into STOPPING
      (_begin_stop) sets it first
  - id: reference.py:ReferenceController._answer:const:76fa54
    reason: >-
      0 <= raw -> -1 <= raw: raw is the unsigned Command signal of Hmi_SessionCommand, never
      negative, so both bounds admit the same values
  - id: inputs.py:HmiIn:const:5d56c6
    reason: >-
      the console's mode before any session command, 0 -> 1: the mode is read only when a
      command is acted on, after the same frame's Mode has been stored
  - id: reference.py:ReferenceController._telemetry:const:cb9cb5
    reason: >-
      range(2) -> range(4) over the sides: the extra sides slice no axes (SERVO_AXES has six)
      and append 0.0 errors that nothing reads; only errs[0] and errs[1] are sent
  - id: reference.py:ReferenceController._telemetry:const:ec77df
    reason: >-
      range(2) -> range(3) over the sides: the same as range(4), one unread 0.0 more
  - id: reference.py:ReferenceController._telemetry:const:5f36af
    reason: >-
      a side's error starting at -1.0 instead of 0: with a finite setpoint the max is a
      distance (>= 0); with none it stays -1.0 and the codec clips it to the signal's minimum 0
  - id: reference.py:ReferenceController.__init__:const:41a41f
    reason: >-
      bend_t0's initial value: every lateral-bend START sets it before the bend plan that reads
      it exists (every reader is guarded by self.bend is not None)
  - id: reference.py:ReferenceController.__init__:const:844d03
    reason: >-
      plan_t0's initial value: every session START sets it before the crawl plan that reads it
      exists (every reader is guarded by self.plan is not None)
  - id: reference.py:ReferenceController._move_to.motion:const:5241a1
    reason: >-
      out[9:12] -> out[9:24] on a list of 12 values: a slice past the end stops at the end, the
      same three values
  - id: reference.py:ReferenceController._heartbeat:const:f1d314
    reason: >-
      the heartbeat's FaultCode & 0xF -> & 7: the reference never enters fault protocol (8), no
      code path sets it; its codes 0-7 are unchanged by either mask
  - id: reference.py:ReferenceController.__init__:del:13959c
    reason: >-
      _over_cap only decides whether the over-cap warning is logged; it is written every
      monitor cycle before the first cycle that reads it (a force above the cap while moving);
      nothing on the bus changes
  - id: reference.py:ReferenceController._lost:del:60fc69
    reason: >-
      the set only keeps a lost heartbeat's warning to one log line; the mutant logs it every
      cycle, nothing on the bus changes
  - id: inputs.py:HmiIn:const:17c857
    reason: >-
      speed_percent's default before any Hmi_SessionCommand: the console sends that message
      cyclically from its first frame, and every frame sets speed_percent (_on_session)
  - id: reference.py:ReferenceController._drive_command:const:4d471f
    reason: >-
      the fault reset of a drive left in FAULT alternates DISABLE_VOLTAGE and FAULT_RESET on
      cycle % 2; % 4 gives FAULT_RESET three cycles in four, still a rising edge every 20 ms:
      the drive resets on the first edge, at most 15 ms later, inside the 0.5 s a drive may take
  - id: reference.py:ReferenceController._active:const:b4c659
    reason: >-
      the threshold below which a path tangent counts as zero, 1e-9 -> 2e-9 (m per s of crawl
      time): a tangent norm inside (1e-9, 2e-9] at a 5 ms sample is a float coincidence the
      crawl's eq. 4 path does not produce (its speeds are 1e-3 and more, or 0 at a rest)
  - id: reference.py:ReferenceController._send_setpoints:const:93ecd7
    reason: >-
      TorqueLimit 100 -> 101: the signal's DBC range is [0|100] %, and every setpoint goes
      through the codec's clip before it is encoded, so the frame carries 100 % either way
  - id: reference.py:ReferenceController._move_to:const:78040f
    reason: >-
      the slice target[3 * i : 3 * i + 3] -> target[3 * i : 3 * i + 4]: for the left side
      (i = 0) it also takes the right's X, but axes_to_pose reads only elements 0-2 of its
      axes, and for the right side (i = 1) the array ends after three
  - id: reference.py:ReferenceController._forget_session:del:3e1c05
    reason: >-
      RESET's zeroing of the last commanded velocities: RESET is accepted only in fault and
      estop_latched, where every drive is commanded DisableVoltage, and _send_setpoints zeroes
      a disabled drive's velocity every cycle; the state that accepted RESET was on the bus
      (so at least one such cycle ran) before any RESET could be sent
  - id: reference.py:ReferenceController._send_setpoints:del:ecfbe5
    reason: >-
      the setpoint of an axis with neither a setpoint nor a drive position falls back to 0.0:
      without that line it stays NaN, and the codec's clip sends a non-finite value as the
      signal's default, 0 clipped into its range, which is 0.0 for every handle axis
  - id: monitor.py:plausibility:swap:a3bb95
    reason: >-
      rz - t[3] -> t[3] - rz inside math.hypot: the difference only changes sign, and hypot
      of (a, -b) is hypot of (a, b) exactly
  - id: reference.py:ReferenceController._answer:const:5defab
    reason: >-
      the reply's Command for a raw command outside 0-4 (0 -> 1): Hmi_SessionCommand.Command
      is an unsigned 4-bit signal with the DBC range [0|4], and the controller's port drops a
      frame whose value is out of range before _on_session reads it, so no raw value above 4
      ever reaches _answer
  - id: reference.py:ReferenceController.__init__:const:cf134f
    reason: >-
      the tail stepper's last reported state before its first status frame (0 -> -1): the
      state is only ever compared with StepperState.FAULT (is a FaultReset due), which neither
      value is, and the first TailStepper_Status overwrites it

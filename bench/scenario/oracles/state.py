"""The controller's states: the final one, the state machine on the bus, sessions that ran.

- ``final_state``: the last Controller_State's state and fault are the expected ones;
- ``state_machine`` (REQ-PROT-006, on every run): Controller_State carries only values of the
  DBC's tables and changes state only along the session state machine;
- ``sessions`` (REQ-SAFE-012, REQ-MOT-006): at least ``min`` sessions ran (a START accepted and
  the controller running), so stop and restart, and re-setup after a fault, are shown.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from bench.protocol import Command, FaultCode, Mode, Reject, State
from bench.report.results import CheckResult
from bench.requirements import requirement
from bench.scenario.model import Check
from bench.scenario.oracles import CheckKind, register
from bench.scenario.oracles.common import not_judged, result, state_name
from bench.scenario.parsing import enum_value
from bench.scenario.record import RunRecord


def _name(enum: Any, v: int) -> str:
    return enum(v).name.lower() if v in enum._value2member_map_ else f"unknown {enum.__name__} {v}"


def final_state(record: RunRecord, check: Check) -> CheckResult:
    """The last Controller_State frame's state and fault equal the expected ones; a value no
    table of the DBC knows fails, naming it."""
    tl = record.timeline
    if not len(tl):
        return not_judged(check, "final_state: no Controller_State frame received")
    st, fc = int(tl.state[-1]), int(tl.fault[-1])
    want_state, want_fault = check.get("state"), check.get("fault")
    wrong: list[str] = []
    if st not in State._value2member_map_:
        wrong.append(f"state value {st} is in no DBC table")
    if fc not in FaultCode._value2member_map_:
        wrong.append(f"fault code {fc} is in no DBC table")
    if want_state is not None and st != int(want_state):
        wrong.append(f"state {_name(State, st)}, expected {State(want_state).name.lower()}")
    if want_fault is not None and fc != int(want_fault):
        wrong.append(f"fault {_name(FaultCode, fc)}, expected {FaultCode(want_fault).name.lower()}")
    at = f"at t={float(tl.t_s[-1]):.3f} s"
    if wrong:
        msg = f"final_state: {'; '.join(wrong)} ({at})"
        refused = record.refusals[-3:]
        if refused:
            msg += "; last refusals: " + ", ".join(
                f"{_name(Command, r.command)} -> {_name(Reject, r.reason)} (t={r.t_s:.3f} s)"
                for r in refused
            )
        return result(check, None, None, "", False, msg, t_s=float(tl.t_s[-1]))
    return result(
        check,
        None,
        None,
        "",
        True,
        f"final_state: {_name(State, st)}, fault {_name(FaultCode, fc)} ({at})",
    )


def state_machine(record: RunRecord, check: Check) -> CheckResult:
    """No Controller_State with a state, mode or fault outside the DBC's tables, a fault code in
    a state that has none, a mode where no session runs, and no state change the session state
    machine does not have (REQ-PROT-006's transitions)."""
    tl = record.timeline
    if not len(tl):
        return not_judged(check, "state_machine: no Controller_State frame received", "frames")
    allowed = {
        State[k.upper()]: {State[v.upper()] for v in vs}
        for k, vs in requirement("REQ-PROT-006").extra["transitions"].items()
    }
    bad: list[tuple[float, str]] = []
    for i in range(len(tl)):
        st, md, fc = int(tl.state[i]), int(tl.mode[i]), int(tl.fault[i])
        t = float(tl.t_s[i])
        for enum, v in ((State, st), (Mode, md), (FaultCode, fc)):
            if v not in enum._value2member_map_:
                bad.append((t, f"{enum.__name__} {v} is in no DBC table"))
        if fc != int(FaultCode.NONE) and st in _NO_FAULT:
            bad.append((t, f"{state_name(st)} with fault {_name(FaultCode, fc)}"))
        if md != int(Mode.NONE) and st in _NO_MODE:
            bad.append((t, f"{state_name(st)} in mode {_name(Mode, md)} (no session runs)"))
        if i and st in State._value2member_map_:
            prev = int(tl.state[i - 1])
            known = prev in State._value2member_map_
            if prev != st and known and State(st) not in allowed.get(State(prev), set()):
                bad.append((t, f"{state_name(prev)} -> {state_name(st)}"))
    bad.extend(_modes_while_running(record))
    bad.extend(_uncommanded(record))
    bad.sort()
    if bad:
        return result(
            check,
            len(bad),
            0,
            "frames",
            False,
            f"state_machine: {len(bad)} frame(s): first at t={bad[0][0]:.3f} s: "
            + "; ".join(b for _, b in bad[:3]),
            t_s=bad[0][0],
        )
    changes = int(np.count_nonzero(np.diff(tl.state)))
    return result(
        check,
        0,
        0,
        "frames",
        True,
        f"state_machine: {len(tl)} Controller_State frames, {changes} state change(s), "
        "all along the state machine",
    )


#: states whose fault code must be none (RESET clears it; a stop toward fault may carry it)
_NO_FAULT = frozenset(int(s) for s in (State.IDLE, State.SETUP, State.READY, State.RUNNING))
#: states whose mode must be none: no session runs (a session's mode is reported while it runs
#: and stops, and may stay in fault or estop_latched, where it tells what was cut short)
_NO_MODE = frozenset(int(s) for s in (State.IDLE, State.SETUP, State.READY))

#: state changes only a console command makes: the command the controller must have accepted
#: since the state before it began (a RESET to leave a latch, a SETUP, a START, ...)
COMMANDED = {
    (State.FAULT, State.IDLE): Command.RESET,
    (State.ESTOP_LATCHED, State.IDLE): Command.RESET,
    (State.IDLE, State.SETUP): Command.SETUP,
    (State.READY, State.SETUP): Command.SETUP,
    (State.READY, State.RUNNING): Command.START,
    (State.SETUP, State.IDLE): Command.STOP,
}


def _uncommanded(record: RunRecord) -> list[tuple[float, str]]:
    """State changes of :data:`COMMANDED` with no accepted command of their kind since the
    previous state change (e.g. leaving estop_latched when the button is released, no RESET)."""
    tl = record.timeline
    changes = np.flatnonzero(np.diff(tl.state)) + 1
    if not changes.size:
        return []
    accepted: dict[int, np.ndarray] = {}
    for c in set(COMMANDED.values()):
        accepted[int(c)] = np.array([e.t_s for e in record.accepted_commands(int(c))])
    out: list[tuple[float, str]] = []
    since = float(tl.t_s[0]) - 1.0
    for i in changes.tolist():
        prev, st, t = int(tl.state[i - 1]), int(tl.state[i]), float(tl.t_s[i])
        known = prev in State._value2member_map_ and st in State._value2member_map_
        cmd = COMMANDED.get((State(prev), State(st))) if known else None
        if cmd is not None:
            times = accepted[int(cmd)]
            if not np.any((times > since - 1e-9) & (times <= t + 1e-9)):
                out.append((t, f"{state_name(prev)} -> {state_name(st)} with no accepted "
                               f"{cmd.name} since t={max(since, 0.0):.3f} s"))  # fmt: skip
        since = float(tl.t_s[i - 1])
    return out


def _modes_while_running(record: RunRecord) -> list[tuple[float, str]]:
    """Running frames whose mode is not the one the accepted START asked for."""
    tl = record.timeline
    starts = [(e.t_s, int(e.info.get("mode", 0)))
              for e in record.accepted_commands(int(Command.START))]  # fmt: skip
    out: list[tuple[float, str]] = []
    for k, (t0, mode) in enumerate(starts):
        t1 = starts[k + 1][0] if k + 1 < len(starts) else float("inf")
        m = (tl.t_s > t0) & (tl.t_s < t1) & (tl.state == int(State.RUNNING)) & (tl.mode != mode)
        hit = np.flatnonzero(m)
        if hit.size:
            i = int(hit[0])
            out.append((float(tl.t_s[i]), f"running in mode {_name(Mode, int(tl.mode[i]))}, "
                        f"the START asked for {_name(Mode, mode)}"))  # fmt: skip
    return out


def sessions(record: RunRecord, check: Check) -> CheckResult:
    """At least ``min`` sessions ran: an accepted START followed by the controller running."""
    want = int(check.get("min", 1))
    tl = record.timeline
    starts = [r.t_s for r in record.replies if r.command == int(Command.START) and r.accepted]
    ran = 0
    for t in starts:
        after = (tl.t_s >= t) & (tl.t_s <= t + 0.5)
        if (tl.state[after] == int(State.RUNNING)).any():
            ran += 1
    passed = ran >= want
    return result(
        check,
        ran,
        want,
        "sessions",
        passed,
        f"sessions: {ran} session(s) ran ({len(starts)} START accepted), "
        f"{'>=' if passed else '<'} {want}",
    )


def _parse_final(ctx: Any, body: dict[str, Any], params: dict[str, Any], kp: Any) -> None:
    if "state" in params:
        params["state"] = enum_value(State, params["state"])
    if "fault" in params:
        params["fault"] = enum_value(FaultCode, params["fault"])


register(
    CheckKind(
        "final_state",
        {
            "type": "object",
            "additionalProperties": False,
            "description": "the last Controller_State's state and fault",
            "properties": {"state": {"$ref": "#/$defs/state"}, "fault": {"$ref": "#/$defs/fault"}},
            "minProperties": 1,
        },
        final_state,
        lambda p: ("REQ-PROT-006",),
        _parse_final,
    ),
    CheckKind(
        "state_machine",
        {
            "type": "object",
            "additionalProperties": False,
            "description": "REQ-PROT-006: Controller_State values and transitions",
            "properties": {},
        },
        state_machine,
        lambda p: ("REQ-PROT-006",),
        implicit=True,
    ),
    CheckKind(
        "sessions",
        {
            "type": "object",
            "additionalProperties": False,
            "description": "REQ-SAFE-012: at least min sessions ran (restart, re-setup after "
            "faults)",
            "properties": {"min": {"type": "integer", "minimum": 1}},
        },
        sessions,
        lambda p: ("REQ-SAFE-012", "REQ-MOT-006"),
    ),
)

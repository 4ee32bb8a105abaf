"""Safety reactions, judged by what the firmware commanded as well as by what the machine did.

``reaction: {event: E}`` judges every occurrence of event E in the run, each as several results:

===============  ==========================================================================
e-stop           ``.disable`` the seven drives commanded off (REQ-SAFE-001), ``.report``
                 estop_latched with fault estop (REQ-SAFE-002), ``.still`` the handles still
                 (REQ-SAFE-003), ``.reset`` RESET refused while pressed (REQ-SAFE-002)
heartbeat_loss   ``.detect`` a controlled stop reported in time from the node's last
                 heartbeat, ending in the right fault (REQ-SAFE-004 HMI, REQ-SAFE-005 a node),
                 ``.stop`` the handles still after the ramp (REQ-SAFE-010)
force_cap        ``.detect`` (REQ-SAFE-008), ``.stop`` (REQ-SAFE-010)
drive_fault      ``.disable`` the six servo drives off from the drive's FAULT status
                 (REQ-SAFE-007), ``.report`` fault drive_fault (REQ-SAFE-002)
bus_fault        an E2E fault (corrupt, bad_crc, freeze_counter) on a frame the controller
                 receives: ``.disable`` from the third bad frame (REQ-SAFE-009), ``.report``
                 fault e2e (REQ-SAFE-002); a dropped or silenced drive status: ``.detect``
                 (REQ-SAFE-006) and ``.stop``
===============  ==========================================================================

``drives_disabled`` (REQ-SAFE-011, on every run): no setpoint or stepper command other than
disable while the controller reports fault or estop_latched.
Times come from the record: the bench's own frames (``frames_tx``), the controller's commands
and states as received, the injected events; limits from the requirements.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from bench.protocol import Command, DriveCommand, FaultCode, Reject, State, StepperCommand
from bench.report.results import CheckResult
from bench.requirements import limit_si
from bench.scenario.model import Check
from bench.scenario.oracles import CheckKind, register
from bench.scenario.oracles.bus import FAULT_WINDOW_MARGIN_S, bench_jitter, fault_windows
from bench.scenario.oracles.common import not_judged, result, state_name
from bench.scenario.record import (
    BUS_FAULT_START,
    DRIVE_FAULT,
    ESTOP_PRESS,
    ESTOP_RELEASE,
    FORCE_CAP_EXCEEDED,
    HEARTBEAT_LOSS_START,
    HMI_COMMAND,
    SERVO_AXES,
    BoolArray,
    Event,
    FloatArray,
    RunRecord,
    force_cap_events,
)

#: the handles are still when both grips move slower than this ...
STILL_SPEED_M_S = 0.002
#: ... for at least this long (or to the end of the record)
STILL_HOLD_S = 0.1
E2E_FAULTS = ("corrupt", "bad_crc", "freeze_counter")
EVENTS = ("estop", "heartbeat_loss", "force_cap", "drive_fault", "bus_fault")
STOPPED = (State.STOPPING, State.FAULT, State.ESTOP_LATCHED)
MOVING = (State.SETUP, State.RUNNING, State.STOPPING)
DISABLE = int(DriveCommand.DISABLE_VOLTAGE)
STEPPER_DISABLE = int(StepperCommand.DISABLE)
#: drives_disabled: a command frame this soon before the state leaves fault is the reset's
STATE_GRACE_S = 0.025


def _sustained(mask: BoolArray, t: FloatArray, start: int, hold_s: float) -> int | None:
    """First index >= start from which ``mask`` holds for ``hold_s`` (or to the end)."""
    n = len(mask)
    i = start
    while i < n:
        if not mask[i]:
            i += 1
            continue
        j = i
        while j + 1 < n and mask[j + 1]:
            j += 1
            if t[j] - t[i] >= hold_s - 1e-9:
                return i
        if j == n - 1:
            return i
        i = j + 1
    return None


def still_after(record: RunRecord, t0: float) -> float | None:
    """When both handles are still (STILL_SPEED_M_S for STILL_HOLD_S) from ``t0`` on."""
    t = record.t_s
    speed = np.zeros(len(t))
    for s in record.sides.values():
        speed = np.maximum(speed, np.nan_to_num(s.handle_speed_m_s, nan=np.inf))
    i = _sustained(speed < STILL_SPEED_M_S, t, int(np.searchsorted(t, t0)), STILL_HOLD_S)
    return float(t[i]) if i is not None else None


def _state_at(record: RunRecord, t: float) -> int:
    i = record.timeline.index_at(t)
    return int(record.timeline.state[i]) if i >= 0 else -1


def _first_state(
    record: RunRecord, t0: float, states: tuple[State, ...], fault: FaultCode | None = None
) -> tuple[float, int, int] | None:
    """(time, state, fault) of the first Controller_State at/after t0 in ``states``."""
    tl = record.timeline
    m = (tl.t_s >= t0) & np.isin(tl.state, [int(s) for s in states])
    if fault is not None:
        m &= tl.fault == int(fault)
    hit = np.flatnonzero(m)
    if not hit.size:
        return None
    i = int(hit[0])
    return float(tl.t_s[i]), int(tl.state[i]), int(tl.fault[i])


def _all_disabled_at(
    record: RunRecord, t0: float, axes: tuple[str, ...], stepper: bool
) -> float | None:
    """The first time from ``t0`` by which every axis has been commanded off (its first disable
    frame at or after t0); None when one never was."""
    latest = t0
    for axis in (*axes, *(("tail.bend",) if stepper else ())):
        c = record.commands.get(axis)
        if c is None or not len(c):
            return None
        off = STEPPER_DISABLE if axis == "tail.bend" else DISABLE
        hit = np.flatnonzero((c.t_s >= t0) & (c.command == off))
        if not hit.size:
            return None
        latest = max(latest, float(c.t_s[hit[0]]))
    return latest


def _ms(x: float) -> float:
    return x * 1e3


def _timed(
    check: Check,
    record: RunRecord,
    name: str,
    rid: str,
    t0: float,
    t1: float | None,
    what: str,
    why: str,
    extra: str = "",
    ok: bool = True,
) -> CheckResult:
    """A timing result: ``t1 - t0`` against the requirement's limit (None: it never happened)."""
    lim = _ms(limit_si(rid))
    jitter_s, _ = bench_jitter(record)  # on the wall clock, the bench's own timing blurs it
    lim += _ms(jitter_s)
    end = float(record.t_s[-1]) if len(record.t_s) else t0
    if t1 is None:
        return result(
            check,
            None,
            lim,
            "ms",
            False,
            f"{name}: after {why} at t={t0:.3f} s, {what} never happened: not in the "
            f"{end - t0:.3f} s the record goes on (to t={end:.3f} s){extra}",
            t_s=t0,
            name=name,
            requirements=(rid,),
        )
    d = _ms(t1 - t0)
    passed = d <= lim and ok
    digits = 0 if abs(d - lim) >= 1 else 1  # 35.3 ms over a 35 ms limit is not "35 ms"
    msg = (
        f"{name}: {what} {d:.{digits}f} ms after {why} at t={t0:.3f} s "
        f"{'<=' if d <= lim else '>'} limit {lim:g} ms{extra}"
    )
    return result(check, d, lim, "ms", passed, msg, t_s=t0, name=name, requirements=(rid,))


def _force_cap_trip_before(
    record: RunRecord, check: Check, base: str, t_ev: float
) -> CheckResult | None:
    """A force_cap stop the controller reported before the force cap event (the first sample
    over the cap plus its noise margin), judged on the force it had seen: inside the margin
    below the cap it is in time (noise put a frame over the cap first), under it a false trip
    (REQ-SAFE-008 stops for more than the cap, not for less); with no event at all (``t_ev``
    infinite) a stop inside the margin is not judged. None: no stop before the event."""
    tl = record.timeline
    hit = np.flatnonzero((tl.t_s < t_ev) & (tl.fault == int(FaultCode.FORCE_CAP)))
    if not hit.size:
        return None
    t_trip = float(tl.t_s[int(hit[0])])
    lim = record.limits
    upto = record.t_s <= t_trip
    peak = max(
        (float(np.nanmax(s.handle_force_N[upto])) for s in record.sides.values() if upto.any()),
        default=math.nan,
    )
    floor = lim.force_cap_N - lim.force_cap_margin_N
    name = f"{base}.detect"
    near_cap = math.isfinite(peak) and peak >= floor
    if near_cap and not math.isfinite(t_ev):
        msg = (f"{base}: no force went {lim.force_cap_margin_N:.2f} N past the cap; the "
               f"controller stopped for force_cap at t={t_trip:.3f} s with {peak:.1f} N seen, "
               "within the sensors' noise of the cap")  # fmt: skip
        return not_judged(check, msg, "ms")
    if near_cap:
        msg = (f"{name}: fault force_cap reported at t={t_trip:.3f} s, before the force went "
               f"{lim.force_cap_margin_N:.2f} N past the cap (at t={t_ev:.3f} s), with "
               f"{peak:.1f} N seen: within the sensors' noise of the cap")  # fmt: skip
        return result(check, 0.0, _ms(limit_si("REQ-SAFE-008")), "ms", True, msg, t_s=t_trip,
                      name=name, requirements=("REQ-SAFE-008",))  # fmt: skip
    msg = (f"{name}: fault force_cap reported at t={t_trip:.3f} s with at most {peak:.1f} N on "
           f"the handles, under the cap {lim.force_cap_N:g} N less "
           f"{lim.force_cap_margin_N:.2f} N of sensor noise: a false trip")  # fmt: skip
    return result(check, peak, floor, "N", False, msg, t_s=t_trip, name=name,
                  requirements=("REQ-SAFE-008",))  # fmt: skip


def _events(record: RunRecord, event: str) -> list[Event]:
    kinds = {
        "estop": (ESTOP_PRESS,),
        "heartbeat_loss": (HEARTBEAT_LOSS_START,),
        "force_cap": (FORCE_CAP_EXCEEDED,),
        "drive_fault": (DRIVE_FAULT,),
        "bus_fault": (BUS_FAULT_START,),
    }[event]
    evs = record.events_of(*kinds)
    if event == "force_cap" and not evs and math.isfinite(record.limits.force_cap_N):
        lim = record.limits
        evs = force_cap_events(record.t_s, record.sides, lim.force_cap_N, lim.force_cap_margin_N)
    return evs


def _last_tx(record: RunRecord, message: str | None, t: float) -> float | None:
    times = record.frames_tx.get(message or "")
    if times is None or not len(times):
        return None
    before = times[times <= t]
    return float(before[-1]) if before.size else None


def _nth_tx_after(record: RunRecord, message: str | None, t: float, n: int) -> float | None:
    times = record.frames_tx.get(message or "")
    if times is None:
        return None
    after = times[times >= t - 1e-9]
    return float(after[n - 1]) if len(after) >= n else None


def _fault_name(code: int) -> str:
    return FaultCode(code).name.lower() if code in FaultCode._value2member_map_ else f"code {code}"


def _detect_and_stop(
    record: RunRecord,
    check: Check,
    base: str,
    rid: str,
    t_ev: float,
    t_ref: float,
    why: str,
    fault: FaultCode,
) -> list[CheckResult]:
    """A controlled stop: reported in time from ``t_ref``, ending in ``fault``; still after."""
    out = []
    moving = _state_at(record, t_ev) in [int(s) for s in MOVING]
    rep = _first_state(record, t_ev, STOPPED)
    extra, ok = "", True
    if rep is not None:
        end = _first_state(record, rep[0], (State.FAULT, State.ESTOP_LATCHED))
        if end is None:
            extra, ok = "; but it never reported fault", False
        elif end[2] != int(fault):
            extra, ok = (
                (
                    f"; it ended in {state_name(end[1])} with fault {_fault_name(end[2])}, "
                    f"expected {fault.name.lower()}"
                ),
                False,
            )
    reported = f"controlled stop reported ({state_name(rep[1])})" if rep else "a stop report"
    out.append(
        _timed(
            check,
            record,
            f"{base}.detect",
            rid,
            t_ref,
            rep[0] if rep else None,
            reported,
            why,
            extra,
            ok,
        )
    )
    if moving and rep is not None:
        t_still = still_after(record, rep[0])
        out.append(
            _timed(
                check,
                record,
                f"{base}.stop",
                "REQ-SAFE-010",
                rep[0],
                t_still,
                "the handles still",
                "the stop report",
            )
        )
    return out


def reaction(record: RunRecord, check: Check) -> list[CheckResult]:
    """Every occurrence of the check's event, judged as the module docstring says."""
    event = str(check.params["event"])
    evs = _events(record, event)
    if not evs:
        if event == "force_cap":  # it may have stopped before the force ever passed the cap
            early = _force_cap_trip_before(record, check, f"reaction.{event}", math.inf)
            if early is not None:
                return [early]
        return [not_judged(check, f"reaction.{event}: no {event} event in the record", "ms")]
    out: list[CheckResult] = []
    for k, ev in enumerate(evs):
        base = check.name if len(evs) == 1 else f"{check.name}#{k + 1}"
        t = ev.t_s
        if event == "estop":
            out.append(
                _timed(
                    check,
                    record,
                    f"{base}.disable",
                    "REQ-SAFE-001",
                    t,
                    _all_disabled_at(record, t, SERVO_AXES, True),
                    "all six drives and the stepper commanded off",
                    "the e-stop",
                )
            )
            rep = _first_state(record, t, (State.ESTOP_LATCHED,), FaultCode.ESTOP)
            out.append(
                _timed(
                    check,
                    record,
                    f"{base}.report",
                    "REQ-SAFE-002",
                    t,
                    rep[0] if rep else None,
                    "estop_latched (fault estop) reported",
                    "the e-stop",
                    _change(record, t) if rep is None else "",
                )
            )
            out.append(
                _timed(
                    check,
                    record,
                    f"{base}.still",
                    "REQ-SAFE-003",
                    t,
                    still_after(record, t),
                    "the handles still",
                    "the e-stop",
                )
            )
            out.extend(_estop_resets(record, check, base, ev))
        elif event == "heartbeat_loss":
            node = str(ev.info.get("node", "HMI"))
            hmi = node.upper() == "HMI"
            last = _last_tx(record, ev.info.get("message"), t)
            t_ref = last if last is not None else t
            out.extend(
                _detect_and_stop(
                    record,
                    check,
                    base,
                    "REQ-SAFE-004" if hmi else "REQ-SAFE-005",
                    t,
                    t_ref,
                    f"the last {node} heartbeat",
                    FaultCode.HMI_HEARTBEAT if hmi else FaultCode.DRIVE_HEARTBEAT,
                )
            )
        elif event == "force_cap":
            early = _force_cap_trip_before(record, check, base, t)
            if early is not None:
                out.append(early)
                continue
            if _state_at(record, t) not in [int(s) for s in MOVING]:
                out.append(
                    not_judged(
                        check,
                        f"{base}: the force cap was crossed at t={t:.3f} s "
                        "while the machine did not move",
                        "ms",
                    )
                )
                continue
            out.extend(
                _detect_and_stop(
                    record,
                    check,
                    base,
                    "REQ-SAFE-008",
                    t,
                    t,
                    f"the force cap ({ev.detail})",
                    FaultCode.FORCE_CAP,
                )
            )
        elif event == "drive_fault":
            axis = str(ev.info.get("axis", ""))
            status = ev.info.get("status_message")
            t_status = _nth_tx_after(record, status, t, 1) if status else t
            t0 = t_status if t_status is not None else t
            if axis not in SERVO_AXES:
                out.append(not_judged(check, f"{base}: {axis} is not a servo drive", "ms"))
                continue
            out.extend(
                _disable_and_report(
                    record,
                    check,
                    base,
                    "REQ-SAFE-007",
                    t,
                    t0,
                    FaultCode.DRIVE_FAULT,
                    f"{axis}'s FAULT status",
                )
            )
        else:
            out.extend(_bus_fault(record, check, base, ev))
    return out


def _bus_fault(record: RunRecord, check: Check, base: str, ev: Event) -> list[CheckResult]:
    info, t = ev.info, ev.t_s
    kind, msg, group = info.get("fault"), info.get("message"), info.get("group")
    to_controller = info.get("direction", "tx") == "tx"
    every = int(info.get("every", 1) or 1)
    # a bad CRC costs one rejection; a frozen counter two (the frame, then the jump back)
    if kind in E2E_FAULTS and to_controller and msg and every > _REJECTIONS.get(kind, 1):
        return [_isolated_e2e(record, check, base, ev, every)]
    if kind in E2E_FAULTS and to_controller and msg:
        nth = _third_bad(str(kind), every)
        third = _nth_tx_after(record, msg, t, nth)
        if third is None:
            return [not_judged(check, f"{base}: fewer than three bad {msg} frames were sent", "ms")]
        # the next frame of the window is a fourth rejection: the fault must come before it
        fourth = _nth_tx_after(record, msg, t, nth + 1)
        windows = [w for w in fault_windows(record, msg) if w[0] == t]
        if fourth is not None and windows and fourth >= windows[0][1] - FAULT_WINDOW_MARGIN_S:
            fourth = None
        if record.clock == "realtime":
            # on the wall clock the firmware's cycle and the bench's frames jitter against each
            # other by more than the 5 ms between the third and fourth bad frame: the deadline
            # (widened by the bench's lateness) is judged, the frame order is not
            fourth = None
        return _disable_and_report(
            record, check, base, "REQ-SAFE-009", t, third, FaultCode.E2E, f"the third bad {msg}",
            before=(fourth, f"the fourth bad {msg}") if fourth is not None else None,
        )  # fmt: skip
    if kind in ("drop", "silence") and to_controller and group == "status" and msg:
        last = _last_tx(record, msg, t)
        return _detect_and_stop(
            record,
            check,
            base,
            "REQ-SAFE-006",
            t,
            last if last is not None else t,
            f"the last {msg}",
            FaultCode.DRIVE_HEARTBEAT,
        )
    if kind == "silence" and to_controller and info.get("heartbeat"):
        last = _last_tx(record, info.get("heartbeat"), t)
        return _detect_and_stop(
            record,
            check,
            base,
            "REQ-SAFE-005",
            t,
            last if last is not None else t,
            f"the last {info.get('node')} heartbeat",
            FaultCode.DRIVE_HEARTBEAT,
        )
    what = f"{kind} {msg or info.get('node') or 'every message'} ({info.get('direction', 'tx')})"
    return [not_judged(check, f"{base}: no reaction is required of {what}", "ms")]


#: how many frames in a row one bad frame of a kind makes the receiver reject: a bad CRC uses
#: up its counter value (REQ-SAFE-009); a stale counter makes the next good frame a jump too
_REJECTIONS = {"freeze_counter": 2}


def _third_bad(kind: str, every: int) -> int:
    """Which frame of the fault window is the third one in a row the receiver rejects.

    A bad CRC: each faulty frame (the 1st, 2nd, 3rd). A frozen counter keeps the window's first
    value, so its first frame is good and each later one stale: every frame (the 4th); every
    2nd frame: the 3rd (stale), the 4th (a jump from it), the 5th (stale again).
    """
    if kind != "freeze_counter":
        return 3
    return 4 if every == 1 else 5


def _isolated_e2e(record: RunRecord, check: Check, base: str, ev: Event, every: int) -> CheckResult:
    """Every n-th frame bad (n >= 2): never three in a row, so no fault e2e (REQ-SAFE-009)."""
    msg = str(ev.info.get("message"))
    windows = [w for w in fault_windows(record, msg) if w[0] == ev.t_s]
    t0, t1 = windows[0] if windows else (ev.t_s, ev.t_s)
    times = record.frames_tx.get(msg, np.zeros(0))
    end = t1 - FAULT_WINDOW_MARGIN_S  # the injection's own end
    n_bad = -(-int(np.count_nonzero((times >= t0 - 1e-9) & (times < end))) // every)
    tl = record.timeline
    hit = np.flatnonzero((tl.t_s >= t0) & (tl.t_s <= t1 + STATE_GRACE_S)
                         & (tl.fault == int(FaultCode.E2E)))  # fmt: skip
    what = f"isolated bad {msg} frames (every {every}{_ordinal(every)}, about {n_bad})"
    if not hit.size:
        return result(
            check, 0, 0, "faults", True,
            f"{base}: {what} tolerated: no fault e2e (fewer than three in a row)",
            name=base, requirements=("REQ-SAFE-009",),
        )  # fmt: skip
    at = float(tl.t_s[hit[0]])
    return result(
        check, 1, 0, "faults", False,
        f"{base}: the controller reported fault e2e at t={at:.3f} s on {what}: fewer than "
        f"three bad frames in a row must be dropped without a fault",
        t_s=at, name=base, requirements=("REQ-SAFE-009",),
    )  # fmt: skip


def _ordinal(n: int) -> str:
    return "th" if 10 <= n % 100 <= 20 else {1: "st", 2: "nd", 3: "rd"}.get(n % 10, "th")


def _disable_and_report(
    record: RunRecord,
    check: Check,
    base: str,
    rid: str,
    t_ev: float,
    t_from: float,
    fault: FaultCode,
    why: str,
    before: tuple[float, str] | None = None,
) -> list[CheckResult]:
    """An immediate fault: every servo drive commanded off (``rid``) and the fault reported
    (REQ-SAFE-002), both timed from ``t_from`` (the frame that made the fault).

    ``before``: a later frame the disable must precede (the fourth bad frame in a row: a
    firmware that waits for it tolerates more than the requirement allows, however fast)."""
    rep = _first_state(record, t_ev, (State.FAULT,), fault)
    t_off = _all_disabled_at(record, t_from, SERVO_AXES, False)
    extra, ok = "", True
    if before is not None and t_off is not None and t_off > before[0] + 1e-9:
        extra, ok = f"; only after {before[1]} at t={before[0]:.3f} s", False
    return [
        _timed(check, record, f"{base}.disable", rid, t_from, t_off,
               "all six drives commanded off", why, extra, ok),
        _timed(check, record, f"{base}.report", "REQ-SAFE-002", t_from, rep[0] if rep else None,
               f"fault {fault.name.lower()} reported", why,
               _change(record, t_ev) if rep is None else ""),
    ]  # fmt: skip


def _estop_resets(record: RunRecord, check: Check, base: str, ev: Event) -> list[CheckResult]:
    release = [e.t_s for e in record.events_of(ESTOP_RELEASE) if e.t_s > ev.t_s]
    t_rel = min(release) if release else math.inf
    resets = [
        e.t_s
        for e in record.events_of(HMI_COMMAND)
        if int(e.info.get("command", -1)) == int(Command.RESET) and ev.t_s < e.t_s < t_rel
    ]
    out = []
    for k, t in enumerate(resets):
        name = f"{base}.reset" if len(resets) == 1 else f"{base}.reset#{k + 1}"
        got = [
            r for r in record.replies if t <= r.t_s <= t + 0.5 and r.command == int(Command.RESET)
        ]
        if not got:
            text, ok = f"no reply to RESET at t={t:.3f} s", False
        elif got[0].accepted or got[0].reason != int(Reject.ESTOP_PRESSED):
            why = "accepted" if got[0].accepted else f"refused with reason {got[0].reason}"
            text, ok = f"RESET at t={t:.3f} s while the e-stop was pressed was {why}", False
        else:
            text, ok = f"RESET at t={t:.3f} s refused with estop_pressed while pressed", True
        out.append(
            result(
                check,
                None,
                None,
                "",
                ok,
                f"{name}: {text}",
                t_s=t,
                name=name,
                requirements=("REQ-SAFE-002",),
            )
        )
    return out


def _change(record: RunRecord, t: float) -> str:
    tl = record.timeline
    i = tl.index_at(t)
    if i < 0 or i + 1 >= len(tl):
        return ""
    later = np.flatnonzero(tl.state[i + 1 :] != tl.state[i])
    if not later.size:
        return f" (the controller stays {state_name(int(tl.state[i]))})"
    j = i + 1 + int(later[0])
    return (
        f" (the controller went {state_name(int(tl.state[i]))} -> "
        f"{state_name(int(tl.state[j]))}, fault {_fault_name(int(tl.fault[j]))}, at "
        f"+{(tl.t_s[j] - t) * 1e3:.0f} ms)"
    )


def drives_disabled(record: RunRecord, check: Check) -> CheckResult:
    """No setpoint command other than DisableVoltage, and no stepper command other than Disable,
    while the controller reports fault or estop_latched (REQ-SAFE-011)."""
    tl = record.timeline
    bad_states = [int(State.FAULT), int(State.ESTOP_LATCHED)]
    if not len(tl) or not np.isin(tl.state, bad_states).any():
        return not_judged(check, "drives_disabled: the controller was never in fault or e-stop")
    first: tuple[float, str, int, str] | None = None
    count = 0
    for axis, c in record.commands.items():
        if not len(c):
            continue
        off = STEPPER_DISABLE if axis == "tail.bend" else DISABLE
        i0 = np.searchsorted(tl.t_s, c.t_s, side="right") - 1
        i1 = np.searchsorted(tl.t_s, c.t_s + STATE_GRACE_S, side="right") - 1
        s0 = np.where(i0 >= 0, tl.state[np.clip(i0, 0, None)], -1)
        s1 = np.where(i1 >= 0, tl.state[np.clip(i1, 0, None)], -1)
        bad = np.isin(s0, bad_states) & np.isin(s1, bad_states) & (c.command != off)
        if bad.any():
            count += int(bad.sum())
            k = int(np.flatnonzero(bad)[0])
            if first is None or c.t_s[k] < first[0]:
                first = (float(c.t_s[k]), axis, int(c.command[k]), state_name(int(s0[k])))
    if first is None:
        return result(
            check,
            0,
            0,
            "frames",
            True,
            "drives_disabled: every drive and the stepper commanded off in fault and e-stop",
        )
    t, axis, cmd, st = first
    return result(
        check,
        count,
        0,
        "frames",
        False,
        f"drives_disabled: {count} command frame(s) not off while in fault/e-stop, "
        f"first {axis} command {cmd} at t={t:.3f} s in {st}",
        t_s=t,
    )


def _parse_reaction(ctx: Any, body: dict[str, Any], params: dict[str, Any], kp: Any) -> None:
    if "max_s" in params:
        raise ctx.err(
            "a reaction's limits come from the requirements (assets/requirements.yaml); "
            "max_ms is no longer read",
            *kp,
            "max_ms",
        )


def _injected_events(probe: Any) -> list[dict[str, Any]]:
    """A reaction check per kind of event the scenario's steps inject (every injection is
    judged, whether or not the scenario asked for it)."""
    from bench.scenario.loader import TRIGGERS

    out: list[dict[str, Any]] = []
    for event, (step_kind, inject) in TRIGGERS.items():
        if any(s.kind == step_kind and (not inject or getattr(s, "event", None) == inject)
               for s in probe.steps):  # fmt: skip
            out.append({"event": event})
    return out


def _reaction_reqs(p: Any) -> tuple[str, ...]:
    return {
        "estop": ("REQ-SAFE-001", "REQ-SAFE-002", "REQ-SAFE-003"),
        "heartbeat_loss": ("REQ-SAFE-004", "REQ-SAFE-005", "REQ-SAFE-010"),
        "force_cap": ("REQ-SAFE-008", "REQ-SAFE-010"),
        "drive_fault": ("REQ-SAFE-007", "REQ-SAFE-002"),
        "bus_fault": ("REQ-SAFE-009", "REQ-SAFE-006", "REQ-SAFE-002", "REQ-SAFE-010"),
    }[str(p["event"])]


register(
    CheckKind(
        "reaction",
        {
            "type": "object",
            "additionalProperties": False,
            "description": "REQ-SAFE-001..010: the firmware's reaction to every occurrence of "
            "an event (limits from the requirements)",
            "required": ["event"],
            "properties": {
                "event": {"enum": list(EVENTS)},
                "max_ms": {
                    "type": "number",
                    "minimum": 0,
                    "description": "no longer read: the limits are the requirements'",
                },
            },
        },
        reaction,
        _reaction_reqs,
        _parse_reaction,
        base_name=lambda p: f"reaction.{p['event']}",
        implicit=True,
        implicit_params=_injected_events,
    ),
    CheckKind(
        "drives_disabled",
        {
            "type": "object",
            "additionalProperties": False,
            "description": "REQ-SAFE-011: every drive commanded off in fault and e-stop",
            "properties": {},
        },
        drives_disabled,
        lambda p: ("REQ-SAFE-011",),
        implicit=True,
        applies=lambda s: True,
    ),
)

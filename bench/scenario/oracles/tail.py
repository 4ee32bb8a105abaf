"""The tail stage (lateral-bend correction): bend angle, hold time, lost steps.

- ``bend_angle`` (REQ-BEND-001): every hold beyond half the target is within the limit of
  +target or -target (the session's BendAngle unless the check gives ``target_deg``), and the
  stage is back at 0 when the session reports ready (at its end or after a STOP);
- ``bend_hold`` (REQ-BEND-002): each hold lasts the session's HoldTime;
- ``lost_steps`` (REQ-BEND-003): the stepper's reported angle against the stage's true angle.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from bench.protocol import Command, Mode, State
from bench.report.results import CheckResult
from bench.scenario.model import Check
from bench.scenario.oracles import CheckKind, register
from bench.scenario.oracles.common import (
    DEG,
    POSITIVE,
    limit,
    no_looser,
    not_judged,
    obj,
    result,
)
from bench.scenario.record import HMI_COMMAND, BoolArray, FloatArray, RunRecord

#: lost_steps: a hybrid stepper's rotor lags its microstep count by less than one full step
#: until it slips (a slip costs 4 full steps), so a deviation inside this band is no lost step
LOST_STEPS_BAND = 1.0
#: lost_steps / bend_angle: the stage is at rest when it moved less than these over REST_WINDOW_S
REST_WINDOW_S = 0.1
REST_STEPS = 0.5
BEND_REST_RAD = math.radians(0.02)
#: bend_angle: shortest hold that counts
BEND_HOLD_MIN_S = 0.3


def _rest(t: FloatArray, x: FloatArray, band: float) -> BoolArray:
    """Samples where ``x`` moved less than ``band`` over the last REST_WINDOW_S."""
    dt = float(np.median(np.diff(t))) if len(t) > 1 else 1.0
    k = max(1, int(round(REST_WINDOW_S / dt)))
    out = np.zeros(len(x), dtype=bool)
    if len(x) > k:
        out[k:] = np.abs(x[k:] - x[:-k]) < band
    return out & np.isfinite(x)


def _bend_sessions(record: RunRecord) -> list[dict[str, Any]]:
    """The lateral-bend STARTs the controller accepted, with their parameters and time."""
    return [
        {**e.info, "t": e.t_s}
        for e in record.accepted_commands(int(Command.START))
        if int(e.info.get("mode", -1)) == int(Mode.LATERAL_BEND)
    ]


def _holds(record: RunRecord, target: float) -> list[tuple[float, float, float]]:
    """(start, duration, held angle) of every still stretch beyond half the target."""
    t, x = record.t_s, record.tail.true_rad
    rest = _rest(t, x, BEND_REST_RAD) & (np.abs(x) >= 0.5 * abs(target))
    holds: list[tuple[float, float, float]] = []
    i = 0
    while i < len(x):
        if not rest[i]:
            i += 1
            continue
        j = i
        while j + 1 < len(x) and rest[j + 1]:
            j += 1
        # the stage was still for REST_WINDOW_S before the first "rest" sample
        start = max(float(t[i]) - REST_WINDOW_S, float(t[0]))
        if t[j] - start >= BEND_HOLD_MIN_S:
            holds.append((start, float(t[j]) - start, float(np.median(x[i : j + 1]))))
        i = j + 1
    return holds


def _interrupted(record: RunRecord, t_start: float) -> float | None:
    """When the bend session was cut short (a STOP, a stop or fault state), or None."""
    tl = record.timeline
    cut = np.flatnonzero(
        (tl.t_s > t_start)
        & np.isin(tl.state, [int(State.STOPPING), int(State.FAULT), int(State.ESTOP_LATCHED)])
    )
    stops = [
        e.t_s
        for e in record.events_of(HMI_COMMAND)
        if e.t_s > t_start and int(e.info.get("command", -1)) == int(Command.STOP)
    ]
    times = [float(tl.t_s[cut[0]])] if cut.size else []
    times += stops
    return min(times) if times else None


def _target(record: RunRecord, check: Check) -> float | None:
    given = check.get("target_rad")
    if given is not None:
        return float(given)
    targets = {round(float(s.get("bend_rad", 0.0)), 9) for s in _bend_sessions(record)}
    return targets.pop() if len(targets) == 1 else None


def bend_angle(record: RunRecord, check: Check) -> CheckResult:
    """The stage holds the target: every hold beyond half the target is within tol of +target
    or -target (the bend plan mirrors it), the first one on the target's side, and there is at
    least one. Value: the worst |held - target| (deg)."""
    target = _target(record, check)
    if target is None:
        return not_judged(
            check, "bend_angle: no single lateral-bend target in the run; give target_deg", "deg"
        )
    tol = limit(check, "tol_rad", "REQ-BEND-001") * DEG
    x = record.tail.true_rad
    if not np.isfinite(x).any():
        return not_judged(check, "bend_angle: no tail stage angle in the record", "deg")
    holds = _holds(record, target)
    if not holds:
        peak = float(np.nanmax(np.abs(x))) * DEG
        return result(
            check,
            abs(abs(target) * DEG - peak),
            tol,
            "deg",
            False,
            f"bend_angle: never held a bend near {target * DEG:g} deg (at rest for "
            f">= {BEND_HOLD_MIN_S:g} s); the stage reached at most {peak:.2f} deg",
        )
    errs = [(abs(abs(h) - abs(target)) * DEG, s, d, h) for s, d, h in holds]
    err, start, dur, held = max(errs)
    first = holds[0][2]
    sign_ok = math.copysign(1.0, first) == math.copysign(1.0, target) or target == 0
    back = _back_at_zero(record)
    passed = err <= tol and sign_ok and (back is None or abs(back[1]) * DEG <= tol)
    msg = (
        f"bend_angle: worst hold {held * DEG:.3f} deg for {dur:.2f} s from t={start:.3f} s, "
        f"target {target * DEG:g} +/- {tol:g} deg ({len(holds)} hold(s))"
    )
    if not sign_ok:
        msg += f"; the first hold bends the wrong way ({first * DEG:.2f} deg)"
    if back is not None and abs(back[1]) * DEG > tol:
        msg += (f"; when the session ended (ready at t={back[0]:.3f} s) the stage stood at "
                f"{back[1] * DEG:.3f} deg, not back at 0")  # fmt: skip
    elif back is not None:
        msg += f"; back at {back[1] * DEG:.3f} deg when ready at t={back[0]:.3f} s"
    return result(check, err, tol, "deg", passed, msg, t_s=start)


def _back_at_zero(record: RunRecord) -> tuple[float, float] | None:
    """(time, stage angle) when an accepted bend session first reported ready after it ran:
    at its end or after a STOP (not after a fault or an e-stop, which leave the stage where
    it stood)."""
    sessions = _bend_sessions(record)
    if len(sessions) != 1:
        return None
    tl = record.timeline
    t0 = float(sessions[0]["t"])
    run = np.flatnonzero((tl.t_s > t0) & (tl.state == int(State.RUNNING)))
    if not run.size:
        return None
    ready = np.flatnonzero((tl.t_s > tl.t_s[run[0]]) & (tl.state == int(State.READY)))
    if not ready.size:
        return None
    between = tl.state[run[0] : ready[0]]
    if np.isin(between, [int(State.FAULT), int(State.ESTOP_LATCHED)]).any():
        return None
    t = float(tl.t_s[ready[0]])
    i = min(int(np.searchsorted(record.t_s, t)), len(record.t_s) - 1)
    return t, float(record.tail.true_rad[i])


def bend_hold(record: RunRecord, check: Check) -> CheckResult:
    """Every hold at the bend target lasts the session's HoldTime within the limit, and there
    are two per repetition (+target, -target)."""
    sessions = _bend_sessions(record)
    if len(sessions) != 1:
        return not_judged(
            check, f"bend_hold: {len(sessions)} lateral-bend sessions in the run", "s"
        )
    s = sessions[0]
    hold, reps = float(s.get("hold_s", 0.0)), max(1, int(s.get("repetitions", 1)))
    target = float(s.get("bend_rad", 0.0))
    tol = limit(check, "tol_s", "REQ-BEND-002")
    holds = _holds(record, target)
    ended = _interrupted(record, float(s.get("t", 0.0)))
    if ended is not None:  # a stop or a fault cut the session short: judge the whole holds only
        holds = [h for h in holds if h[0] + h[1] < ended - REST_WINDOW_S]
        if not holds:
            return not_judged(
                check,
                f"bend_hold: the session was stopped at t={ended:.3f} s before a hold completed",
                "s",
            )
        worst = max(holds, key=lambda h: abs(h[1] - hold))
        err = abs(worst[1] - hold)
        return result(
            check,
            err,
            tol,
            "s",
            err <= tol,
            f"bend_hold: {len(holds)} whole hold(s) before the stop at t={ended:.3f} s, "
            f"worst {worst[1]:.3f} s against {hold:g} s +/- {tol:g} s",
            t_s=worst[0],
        )
    if not holds:
        return result(check, None, tol, "s", False, "bend_hold: no hold at the bend target")
    worst = max(holds, key=lambda h: abs(h[1] - hold))
    err = abs(worst[1] - hold)
    problems = []
    if err > tol:
        problems.append(f"a hold of {worst[1]:.3f} s from t={worst[0]:.3f} s, asked {hold:g} s")
    if len(holds) != 2 * reps:
        problems.append(f"{len(holds)} hold(s), expected {2 * reps} ({reps} repetition(s))")
    msg = (
        f"bend_hold: {len(holds)} hold(s), worst {worst[1]:.3f} s against {hold:g} s +/- {tol:g} s"
    )
    if problems:
        msg = "bend_hold: " + "; ".join(problems)
    return result(check, err, tol, "s", not problems, msg, t_s=worst[0])


def lost_steps(record: RunRecord, check: Check) -> CheckResult:
    """|reported - true| stage angle in full motor steps, at rest (the status frame lags in
    motion), rounded, with deviations inside LOST_STEPS_BAND counted as none."""
    lim = int(limit(check, "max_steps", "REQ-BEND-003"))
    spr = record.limits.tail_steps_per_rad
    if not math.isfinite(spr):
        return not_judged(check, "lost_steps: the record has no tail steps per radian", "steps")
    t, true, rep = record.t_s, record.tail.true_rad, record.tail.reported_rad
    ok = np.isfinite(true) & np.isfinite(rep)
    if not ok.any():
        return not_judged(check, "lost_steps: no tail angles (true and reported)", "steps")
    if float(np.nanmax(np.abs(true))) < BEND_REST_RAD:
        return not_judged(check, "lost_steps: the stage never moved", "steps")
    band = REST_STEPS / spr
    rest = _rest(t, true, band) & _rest(t, rep, band) & ok
    note = ""
    if not rest.any():
        rest = np.zeros(len(t), dtype=bool)
        rest[np.flatnonzero(ok)[-1]] = True
        note = " (the stage never rested; last sample)"
    dev = np.where(rest, np.abs(rep - true) * spr, 0.0)
    i = int(np.argmax(dev))
    lost = 0 if dev[i] <= LOST_STEPS_BAND else int(math.floor(dev[i] + 0.5))
    passed = lost <= lim
    msg = (
        f"lost_steps: {lost} step(s): reported {rep[i] * DEG:.4f} deg vs true "
        f"{true[i] * DEG:.4f} deg at t={t[i]:.3f} s ({dev[i]:.2f} full steps), limit {lim}" + note
    )
    return result(check, lost, lim, "steps", passed, msg, t_s=float(t[i]))


def _parse(rid: str, key: str) -> Any:
    def parse(ctx: Any, body: dict[str, Any], params: dict[str, Any], kp: Any) -> None:
        no_looser(ctx, body, params, key, rid, kp)
        target = params.get("target_rad")
        if target is not None:
            r = ctx.device.machine.tail.bend_rad
            if not r.contains(target):
                raise ctx.err(
                    f"{body['target_deg']} deg outside the tail's bend range "
                    f"[{math.degrees(r.min):g}, {math.degrees(r.max):g}] deg",
                    *kp,
                    "target_deg",
                )

    return parse


def _bends(s: Any) -> bool:
    from bench.scenario.steps.hmi import HmiStep

    return any(isinstance(st, HmiStep) and st.mode is Mode.LATERAL_BEND for st in s.steps)


_POS = POSITIVE

register(
    CheckKind(
        "bend_angle",
        obj(
            "REQ-BEND-001: the tail stage holds +/- the bend target",
            target_deg={"type": "number"},
            tol_deg=_POS,
        ),
        bend_angle,
        lambda p: ("REQ-BEND-001",),
        _parse("REQ-BEND-001", "tol_rad"),
        implicit=True,
        applies=_bends,
    ),
    CheckKind(
        "bend_hold",
        obj("REQ-BEND-002: each hold lasts the session's hold time", tol_s=_POS),
        bend_hold,
        lambda p: ("REQ-BEND-002",),
        _parse("REQ-BEND-002", "tol_s"),
        implicit=True,
        applies=_bends,
    ),
    CheckKind(
        "lost_steps",
        obj(
            "REQ-BEND-003: no lost steps of the tail stepper",
            max_steps={"type": "integer", "minimum": 0},
        ),
        lost_steps,
        lambda p: ("REQ-BEND-003",),
        _parse("REQ-BEND-003", "max_steps"),
        implicit=True,
        applies=_bends,
    ),
)

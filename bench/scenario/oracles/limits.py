"""Limits the machine must keep on every run: range of motion, joint speed, setpoints.

- ``range_of_motion`` (REQ-ROM-001): the measured joints inside the session's ROM n the machine's
  ranges wherever a session is predicted, inside the machine's ranges wherever else it moves;
- ``velocity_limit`` (REQ-ROM-002): the measured joint speeds (and the tail stage's);
- ``setpoint_limits`` (REQ-ROM-003, REQ-ROM-004, REQ-ROM-005): what the firmware commanded each
  handle axis, frame to frame: inside the travel, within the drive's speed and the acceleration
  limits (a hard stop or a setpoint jump fails here even when the plant smooths it);
- ``setpoint_feedforward`` (REQ-ROM-006): each enabled setpoint's VelocityFF is the rate of the
  position setpoints around it (a wrong sign, unit or a stale value fails here);
- ``approach_limits`` (REQ-MOT-009): while the firmware moves the handles to a start pose (setup,
  a stop during setup, and after START until the arms reach the session's start pose), the
  setpoints' speed and acceleration per axis stay within the approach move's bounds.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from bench.protocol import DriveCommand, State
from bench.report.results import CheckResult
from bench.requirements import limit_si, nominal_si, requirement
from bench.scenario.model import Check
from bench.scenario.oracles import CheckKind, register
from bench.scenario.oracles.common import (
    DEG,
    JOINTS,
    MOVING_STATES,
    NON_NEGATIVE,
    limit,
    no_looser,
    not_judged,
    obj,
    result,
    sides_of,
    states_at_samples,
)
from bench.scenario.record import SERVO_AXES, RunRecord

#: velocity_limit: speeds are differences over this span (a 5 ms difference amplifies jitter)
VELOCITY_SPAN_S = 0.02
#: setpoint_limits: frames further apart than this many cycles start a new stretch
SETPOINT_GAP_CYCLES = 1.5
#: approach_limits: speeds and accelerations are differences over this many setpoint cycles
#: (a 5 ms second difference of the 0.01 mm position steps alone is 0.8 m/s^2; over 10 cycles
#: it is 0.008 m/s^2, 4 % of the approach's 0.2 m/s^2)
APPROACH_SPAN_CYCLES = 10


def range_of_motion(record: RunRecord, check: Check) -> CheckResult:
    """q_meas inside ROM n machine range where a session is predicted, and inside the machine's
    joint ranges wherever else the machine moves the arm (controller in setup, running or
    stopping), within the tolerance (REQ-ROM-001); value is the worst excursion (deg). Samples
    where the machine does not move the arm (idle, ready, fault, e-stop) are not judged."""
    tol = limit(check, "tol_rad", "REQ-ROM-001") * DEG
    lim = record.limits
    machine, allowed = lim.machine_range_rad, lim.allowed_rad
    best: tuple[float, str, str, float, float, Any] | None = None
    n_out = 0
    moving = np.isin(states_at_samples(record), [int(x) for x in MOVING_STATES])
    for side in sides_of(check, record):
        s = record.sides[side]
        q = s.q_meas_rad
        ok = np.asarray(np.isfinite(q).all(axis=1)) & (moving | s.predicted)
        bounds = np.where(s.predicted[:, None, None], allowed[None], machine[None])
        exc = np.where(ok[:, None], np.maximum(bounds[:, :, 0] - q, q - bounds[:, :, 1]), -np.inf)
        n_out += int((exc * DEG > tol).any(axis=1).sum())
        if not np.isfinite(exc).any():
            continue
        i, j = divmod(int(np.argmax(exc)), 3)
        if best is None or exc[i, j] > best[0]:
            best = (
                float(exc[i, j]),
                side,
                JOINTS[j],
                float(record.t_s[i]),
                float(q[i, j]),
                bounds[i, j],
            )
    if best is None:
        return not_judged(check, "range_of_motion: the machine never moved the arm", "deg")
    exc_deg = max(best[0] * DEG, 0.0)
    passed = exc_deg <= tol
    lo, hi = (float(b) * DEG for b in best[5])
    where = f"{best[1]} {best[2]} {best[4] * DEG:.2f} deg at t={best[3]:.3f} s"
    if best[0] > 0:
        msg = (
            f"range_of_motion: {where} is {exc_deg:.2f} deg outside [{lo:.1f}, {hi:.1f}] deg "
            f"({'>' if not passed else '<='} tolerance {tol:g} deg; {n_out} sample(s) out)"
        )
    else:
        msg = (
            f"range_of_motion: inside; closest to a limit: {where}, {-best[0] * DEG:.2f} deg "
            f"inside [{lo:.1f}, {hi:.1f}] deg"
        )
    return result(check, exc_deg, tol, "deg", passed, msg, t_s=best[3])


def velocity_limit(record: RunRecord, check: Check) -> CheckResult:
    """Joint speeds (differences of q_meas over VELOCITY_SPAN_S, while that side's drives are
    enabled: an unpowered arm is not the drives' doing) never above the joint speed limit
    (REQ-ROM-002); the tail stage's speed likewise. Value: the worst speed as a % of its limit."""
    allowed = limit(check, "max_pct", "REQ-ROM-002")
    lim = record.limits
    t = record.t_s
    if len(t) < 2:
        return not_judged(check, "velocity_limit: fewer than two samples", "%")
    k = min(max(1, int(round(VELOCITY_SPAN_S / max(record.dt_s, 1e-9)))), len(t) - 1)
    dt = t[k:] - t[:-k]
    candidates: list[tuple[float, str, float, float, float]] = []  # pct, what, t, speed, limit
    vmax = lim.joint_velocity_limit_rad_s
    moved = False
    if np.isfinite(vmax).any():
        for side, s in record.sides.items():
            v = np.abs(s.q_meas_rad[k:] - s.q_meas_rad[:-k]) / dt[:, None]
            powered = s.drives_enabled[k:] & s.drives_enabled[:-k]
            v = np.where(powered[:, None], v, np.nan)
            share = np.where(np.isfinite(vmax)[None], v / vmax[None] * 100.0, np.nan)
            if np.isfinite(share).any():
                moved = moved or bool(np.nanmax(v) > 1e-3)
                i, j = divmod(int(np.nanargmax(share)), 3)
                candidates.append(
                    (
                        float(share[i, j]),
                        f"{side} {JOINTS[j]}",
                        float(t[i + k]),
                        float(v[i, j]),
                        float(vmax[j]),
                    )
                )
    if math.isfinite(lim.tail_velocity_limit_rad_s) and np.isfinite(record.tail.true_rad).any():
        v = np.abs(record.tail.true_rad[k:] - record.tail.true_rad[:-k]) / dt
        if np.isfinite(v).any():
            i = int(np.nanargmax(v))
            tv = lim.tail_velocity_limit_rad_s
            moved = moved or bool(v[i] > 1e-3)
            candidates.append(
                (float(v[i] / tv * 100.0), "tail stage", float(t[i + k]), float(v[i]), tv)
            )
    if not candidates:
        return not_judged(check, "velocity_limit: no joint or stage speed to judge", "%")
    if not moved:
        return not_judged(check, "velocity_limit: nothing moved while powered", "%")
    pct, what, tw, speed, lim_v = max(candidates)
    passed = pct <= allowed
    msg = (
        f"velocity_limit: {what} {speed * DEG:.1f} deg/s at t={tw:.3f} s = {pct:.1f}% of its "
        f"{lim_v * DEG:.1f} deg/s limit {'<=' if passed else '>'} {allowed:g}%"
    )
    return result(check, pct, allowed, "%", passed, msg, t_s=tw)


def setpoint_limits(record: RunRecord, check: Check) -> list[CheckResult]:
    """Every enabled setpoint inside the handle travel (REQ-ROM-004) and, frame to frame, within
    the drive's top speed and the acceleration limit (REQ-ROM-003 linear, REQ-ROM-005 rotary).
    Accelerations are second differences of the positions less the quantisation's bound."""
    lim = record.limits
    enable = int(DriveCommand.ENABLE_OPERATION)
    travel_worst: tuple[float, str, float, float] | None = None  # mm beyond, axis, t, position
    rate_worst: dict[str, tuple[float, str, float, str]] = {}  # rid -> (%, axis, t, what)
    judged = 0
    for axis in SERVO_AXES:
        c = record.commands.get(axis)
        if c is None or not len(c):
            continue
        j = ("handle_x", "handle_z", "handle_phi").index(axis.split(".")[1])
        rid = "REQ-ROM-005" if j == 2 else "REQ-ROM-003"
        amax = nominal_si(rid)
        vmax = float(lim.axis_speed_limit[j])
        res = float(lim.setpoint_resolution[j])
        on = c.command == enable
        if not on.any():
            continue
        judged += 1
        lo, hi = lim.handle_travel[j]
        p = c.position[on]
        beyond = np.maximum(lo - p, p - hi)
        i = int(np.argmax(beyond))
        scale = 1e3 if j < 2 else DEG
        if beyond[i] > 0 and (travel_worst is None or beyond[i] * scale > travel_worst[0]):
            travel_worst = (float(beyond[i] * scale), axis, float(c.t_s[on][i]), float(p[i]))
        for ts, x, _ in _enabled_runs(record, axis):
            if len(ts) < 3:
                continue
            dt = np.diff(ts)
            v = np.diff(x) / dt
            acc = np.diff(v) / dt[1:]
            acc_eff = np.maximum(np.abs(acc) - 2.0 * res / dt[1:] ** 2, 0.0)
            v_eff = np.maximum(np.abs(v) - res / dt, 0.0)
            for share, what, tt in (
                (acc_eff / amax * 100.0, "acceleration", ts[2:]),
                (v_eff / vmax * 100.0 if math.isfinite(vmax) else np.zeros(0), "speed", ts[1:]),
            ):
                if not share.size:
                    continue
                k = int(np.argmax(share))
                if share[k] > rate_worst.get(rid, (-1.0,))[0]:
                    rate_worst[rid] = (float(share[k]), axis, float(tt[k]), what)
    if not judged:
        return [not_judged(check, "setpoint_limits: no enabled setpoint frame received", "%")]
    out: list[CheckResult] = []
    allowed_mm = limit_si("REQ-ROM-004") * 1e3
    if travel_worst is None:
        out.append(
            result(
                check,
                0.0,
                allowed_mm,
                "mm",
                True,
                "setpoint_limits.travel: every enabled setpoint inside the travel",
                name=f"{check.name}.travel",
                requirements=("REQ-ROM-004",),
            )
        )
    else:
        mm, axis, t, pos = travel_worst
        out.append(
            result(
                check,
                mm,
                allowed_mm,
                "mm",
                mm <= allowed_mm,
                f"setpoint_limits.travel: {axis} setpoint {pos:.5f} at t={t:.3f} s is "
                f"{mm:.3f} {'mm' if 'phi' not in axis else 'deg'} outside the travel",
                t_s=t,
                name=f"{check.name}.travel",
                requirements=("REQ-ROM-004",),
            )
        )
    for rid, label in (("REQ-ROM-003", "linear"), ("REQ-ROM-005", "rotary")):
        allowed = limit(check, "max_pct", rid)
        name = f"{check.name}.{label}"
        if rid not in rate_worst:
            continue
        pct, axis, t, what = rate_worst[rid]
        passed = pct <= allowed
        unit = (
            "m/s^2"
            if what == "acceleration" and rid == "REQ-ROM-003"
            else (
                "rad/s^2"
                if what == "acceleration"
                else ("m/s" if rid == "REQ-ROM-003" else "rad/s")
            )
        )
        lim_txt = (
            f"{nominal_si(rid):g} {unit}" if what == "acceleration" else "the drive's top speed"
        )
        msg = (
            f"setpoint_limits.{label}: {axis} setpoint {what} at t={t:.3f} s = {pct:.1f}% of "
            f"{lim_txt} {'<=' if passed else '>'} {allowed:g}%"
        )
        out.append(
            result(check, pct, allowed, "%", passed, msg, t_s=t, name=name, requirements=(rid,))
        )
    return out


def _enabled_runs(
    record: RunRecord, axis: str, keep: Callable[[Any], Any] | None = None
) -> list[tuple[Any, Any, Any]]:
    """(times, positions, VelocityFF) of each stretch of enabled setpoints of ``axis`` (frames
    at most SETPOINT_GAP_CYCLES apart; ``keep``: a further mask, of the frames' times). On the
    wall clock each frame stands for one of the firmware's cycles, as a drive takes it (the
    bench stamps frames when it polls, late and in bursts on a busy host)."""
    c = record.commands.get(axis)
    if c is None or not len(c):
        return []
    on = c.command == int(DriveCommand.ENABLE_OPERATION)
    if keep is not None:
        on = on & keep(c.t_s)
    cycle = record.cycle_s.get(_setpoint_message(record, axis), 0.005)
    out = []
    for a, b, _ in _stretches(c.t_s, on, cycle):
        ts = c.t_s[a:b]
        if record.clock == "realtime":
            ts = ts[0] + cycle * np.arange(len(ts))
        out.append((ts, c.position[a:b], c.velocity[a:b]))
    return out


def _axis_kind(axis: str) -> tuple[bool, str, str]:
    """(rotary, speed unit, acceleration unit) of a servo axis."""
    rot = axis.endswith("phi")
    return rot, ("rad/s" if rot else "m/s"), ("rad/s^2" if rot else "m/s^2")


def setpoint_feedforward(record: RunRecord, check: Check) -> CheckResult:
    """Each enabled setpoint's VelocityFF against the rate of the position setpoints around it
    (the central difference of its neighbours, frames of one stretch), within REQ-ROM-006's
    allowance per axis kind. Value: the worst difference as a % of its allowance."""
    allowed = limit(check, "max_pct", "REQ-ROM-006")
    par = requirement("REQ-ROM-006").parameters
    bound = {False: par["linear_m_s"], True: par["rotary_rad_s"]}
    worst: tuple[float, str, float, float, float] | None = None  # pct, axis, t, vff, rate
    judged = 0
    for axis in SERVO_AXES:
        rot, _, _ = _axis_kind(axis)
        for ts, x, vff in _enabled_runs(record, axis):
            if len(ts) < 3:
                continue
            rate = (x[2:] - x[:-2]) / (ts[2:] - ts[:-2])
            share = np.abs(vff[1:-1] - rate) / bound[rot] * 100.0
            judged += len(share)
            k = int(np.argmax(share))
            if worst is None or share[k] > worst[0]:
                worst = (float(share[k]), axis, float(ts[k + 1]), float(vff[k + 1]),
                         float(rate[k]))  # fmt: skip
    if worst is None:
        return not_judged(check, "setpoint_feedforward: no three enabled setpoints in a row", "%")
    pct, axis, t, vff_w, rate_w = worst
    rot, unit, _ = _axis_kind(axis)
    passed = pct <= allowed
    msg = (
        f"setpoint_feedforward: {axis} VelocityFF {vff_w:+.4f} {unit} at t={t:.3f} s where its "
        f"position setpoints move at {rate_w:+.4f} {unit}: {abs(vff_w - rate_w):.4f} {unit} off "
        f"= {pct:.1f}% of the {bound[rot]:g} {unit} allowed {'<=' if passed else '>'} "
        f"{allowed:g}% ({judged} setpoints judged)"
    )
    return result(check, pct, allowed, "%", passed, msg, t_s=t)


def approach_windows(record: RunRecord) -> Callable[[Any], Any]:
    """Where the firmware moves the handles to a start pose rather than along a crawl, as a
    mask of times: the controller in setup, stopping straight after setup (a STOP during the
    approach), and each crawl session from its accepted START until the arms first reach its
    start pose (the whole session when they never do)."""
    tl = record.timeline
    entries = tl.state == int(State.SETUP)  # per Controller_State: an approach under way
    for i in range(1, len(tl)):  # a stop straight after setup, to the stop's end
        entries[i] |= bool(tl.state[i] == int(State.STOPPING) and entries[i - 1])
    sessions = []
    for a in record.alignment:
        if a.get("t_accepted_s") is None:
            continue
        end = a.get("at_start_s")
        if end is None:
            end = a.get("end_s", math.inf)
        sessions.append((float(a["t_accepted_s"]), float(end)))

    def mask(t: Any) -> Any:
        idx = np.searchsorted(tl.t_s, t, side="right") - 1
        on = (idx >= 0) & entries[np.clip(idx, 0, None)] if len(tl) else np.zeros(len(t), bool)
        for t_acc, end in sessions:
            on |= (t >= t_acc) & (t < end)
        return on

    return mask


def approach_limits(record: RunRecord, check: Check) -> CheckResult:
    """The setpoints of each handle axis while the firmware approaches a start pose (see
    approach_windows): speed (central difference over APPROACH_SPAN_CYCLES each side) and
    acceleration (second difference over that span) against REQ-MOT-009's bounds. Value: the
    worst as a % of its bound."""
    allowed = limit(check, "max_pct", "REQ-MOT-009")
    par = requirement("REQ-MOT-009").parameters
    bounds = {
        False: (par["linear_speed_m_s"], par["linear_accel_m_s2"]),
        True: (par["rotary_speed_rad_s"], par["rotary_accel_rad_s2"]),
    }
    k = APPROACH_SPAN_CYCLES
    worst: tuple[float, str, float, str, float] | None = None  # pct, axis, t, what, value
    moved = False
    approaching = approach_windows(record)
    for axis in SERVO_AXES:
        rot, _, _ = _axis_kind(axis)
        vmax, amax = bounds[rot]
        for ts, x, _ in _enabled_runs(record, axis, approaching):
            if len(ts) < 2 * k + 1:
                continue
            h = (ts[2 * k :] - ts[: -2 * k]) / 2.0
            v = np.abs(x[2 * k :] - x[: -2 * k]) / (2.0 * h)
            acc = np.abs(x[2 * k :] - 2.0 * x[k:-k] + x[: -2 * k]) / h**2
            moved = moved or bool(v.max() > 1e-3)
            for share, what, val in ((v / vmax, "speed", v), (acc / amax, "acceleration", acc)):
                i = int(np.argmax(share))
                if worst is None or share[i] * 100.0 > worst[0]:
                    worst = (float(share[i] * 100.0), axis, float(ts[i + k]), what, float(val[i]))
    if worst is None or not moved:
        return not_judged(check, "approach_limits: no approach move seen", "%")
    pct, axis, t, what, val = worst
    rot, v_unit, a_unit = _axis_kind(axis)
    unit = v_unit if what == "speed" else a_unit
    bound = bounds[rot][0 if what == "speed" else 1]
    passed = pct <= allowed
    msg = (
        f"approach_limits: {axis} setpoint {what} {val:.4f} {unit} at t={t:.3f} s in an "
        f"approach move = {pct:.1f}% of its {bound:g} {unit} {'<=' if passed else '>'} "
        f"{allowed:g}%"
    )
    return result(check, pct, allowed, "%", passed, msg, t_s=t)


def _setpoint_message(record: RunRecord, axis: str) -> str:
    node = {"handle_x": "X", "handle_z": "Z", "handle_phi": "Phi"}[axis.split(".")[1]]
    side = axis.split(".")[0].capitalize()
    name = f"{side}Handle{node}_Setpoint"  # only for the cycle time; the default is 5 ms
    return name


def _stretches(t: Any, on: Any, cycle: float) -> list[tuple[int, int, float]]:
    """[start, end) index ranges where the axis is enabled with frames at most 1.5 cycles apart."""
    out = []
    n = len(t)
    i = 0
    while i < n:
        if not on[i]:
            i += 1
            continue
        j = i + 1
        while j < n and on[j] and t[j] - t[j - 1] <= SETPOINT_GAP_CYCLES * cycle:
            j += 1
        out.append((i, j, cycle))
        i = j
    return out


def _parse_tol(rid: str, key: str) -> Any:
    def parse(ctx: Any, body: dict[str, Any], params: dict[str, Any], kp: Any) -> None:
        params.setdefault("side", "both")
        no_looser(ctx, body, params, key, rid, kp)

    return parse


_POS = NON_NEGATIVE

register(
    CheckKind(
        "range_of_motion",
        obj(
            "REQ-ROM-001: joints inside the range of motion",
            tol_deg=_POS,
            side={"$ref": "#/$defs/side"},
        ),
        range_of_motion,
        lambda p: ("REQ-ROM-001",),
        _parse_tol("REQ-ROM-001", "tol_rad"),
        implicit=True,
        basis="true",
    ),
    CheckKind(
        "velocity_limit",
        obj("REQ-ROM-002: joint speeds below the limit", max_pct=_POS),
        velocity_limit,
        lambda p: ("REQ-ROM-002",),
        _parse_tol("REQ-ROM-002", "max_pct"),
        implicit=True,
    ),
    CheckKind(
        "setpoint_limits",
        obj(
            "REQ-ROM-003/004/005: the firmware's handle setpoints "
            "inside the travel, within speed and acceleration",
            max_pct=_POS,
        ),
        setpoint_limits,
        lambda p: ("REQ-ROM-003", "REQ-ROM-004", "REQ-ROM-005"),
        implicit=True,
    ),
    CheckKind.limited(
        "setpoint_feedforward",
        obj("REQ-ROM-006: each setpoint's VelocityFF is its positions' rate", max_pct=_POS),
        setpoint_feedforward,
        "REQ-ROM-006",
        "max_pct",
        implicit=True,
    ),
    CheckKind.limited(
        "approach_limits",
        obj("REQ-MOT-009: approach moves within their speed and acceleration", max_pct=_POS),
        approach_limits,
        "REQ-MOT-009",
        "max_pct",
        implicit=True,
    ),
)

"""Whole-run checks: one oracle per check kind of the scenario schema.

Each oracle is ``(record, check) -> CheckResult``: it reads a :class:`RunRecord` (SI inside)
and the check's SI parameters and answers in report units (deg, mm, ms, s, %, steps) with a
message a firmware engineer can act on (which side, joint, message, time). :func:`judge` runs
every check of a scenario; an oracle that cannot judge (no data) fails and says what is missing.

Definitions and default thresholds are the module constants below; see each oracle's doc.
Kinematics comes from :mod:`bench.kinematics` (fk, ik, jtraj), never from the plant.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable, Iterable
from typing import Any

import numpy as np

from bench.controller.states import FaultCode, State
from bench.kinematics import fk, ik, jtraj
from bench.report.results import CheckResult
from bench.scenario.model import Check, Scenario
from bench.scenario.record import (
    BUS_FAULT_END,
    BUS_FAULT_START,
    DRIVE_FAULT,
    ESTOP_PRESS,
    FORCE_CAP_EXCEEDED,
    HEARTBEAT_LOSS_END,
    HEARTBEAT_LOSS_START,
    SIDES,
    BoolArray,
    Event,
    FloatArray,
    IntArray,
    RunRecord,
    force_cap_events,
)

log = logging.getLogger(__name__)

JOINTS = ("shoulder", "elbow", "wrist")
DEG = 180.0 / math.pi

#: range_of_motion: tolerance when the check gives none (the loader's default 0 counts as none)
ROM_TOL_DEFAULT_DEG = 0.5
#: reaction: the handles are still when both grips move slower than this ...
STILL_SPEED_M_S = 0.002
#: ... for at least this long (or to the end of the record)
STILL_HOLD_S = 0.1
#: reaction to a controlled stop (heartbeat loss, force cap): once the controller reports the
#: stop, the handles must be still within the plan's ramp plus this margin
STOP_RAMP_MARGIN_S = 1.0
#: reaction: events answered by a controlled stop (a ramp), the others by disabling the drives
CONTROLLED_STOP_EVENTS = ("heartbeat_loss", "force_cap")
REACTION_EVENT_KINDS = {
    "estop": (ESTOP_PRESS,),
    "heartbeat_loss": (HEARTBEAT_LOSS_START,),
    "force_cap": (FORCE_CAP_EXCEEDED,),
    "drive_fault": (DRIVE_FAULT,),
    "bus_fault": (BUS_FAULT_START,),
}
STOP_STATES = (State.STOPPING, State.FAULT, State.ESTOP_LATCHED)
#: reaction to an immediate stop: the controller must also report one of these
REACTION_STATES = {
    "estop": (State.ESTOP_LATCHED,),
    "drive_fault": (State.FAULT, State.ESTOP_LATCHED),
    "bus_fault": (State.FAULT, State.ESTOP_LATCHED),
}
#: cycle_times: intervals starting in the first CYCLE_IGNORE_START_S of the record are ignored
CYCLE_IGNORE_START_S = 0.5
#: cycle_times / e2e: a fault window is widened by this much after its end (and two cycles)
FAULT_WINDOW_MARGIN_S = 0.1
#: e2e: rejection kinds that are end-to-end protection failures
E2E_KINDS = ("crc", "counter_repeated", "counter_skipped")
#: e2e: bus-fault kinds that the end-to-end protection must catch
E2E_FAULTS = ("corrupt", "bad_crc", "freeze_counter")
#: velocity_limit: speeds are differences over this span (a 5 ms difference amplifies jitter)
VELOCITY_SPAN_S = 0.02
#: lost_steps: a hybrid stepper's rotor lags its microstep count by less than one full step
#: until it slips (a slip costs 4 full steps), so a deviation inside this band is no lost step
LOST_STEPS_BAND = 1.0
#: lost_steps / bend_angle: the stage is at rest when it moved less than these over REST_WINDOW_S
REST_WINDOW_S = 0.1
REST_STEPS = 0.5
BEND_REST_RAD = math.radians(0.02)
#: bend_angle: shortest hold that counts
BEND_HOLD_MIN_S = 0.3
#: jtraj_case: boundary velocity (rad/s) and acceleration (rad/s^2) that count as zero
JTRAJ_BOUNDARY_TOL = 1e-9


Oracle = Callable[[RunRecord, Check], CheckResult]


def _result(
    check: Check,
    value: float | None,
    limit: float | None,
    unit: str,
    passed: bool,
    message: str,
) -> CheckResult:
    v = None if value is None or not math.isfinite(value) else float(value)
    lim = None if limit is None or not math.isfinite(limit) else float(limit)
    return CheckResult(check.name, v, lim, unit, bool(passed), message, check.line)


def _fail(check: Check, message: str, unit: str = "") -> CheckResult:
    return CheckResult(check.name, None, None, unit, False, message, check.line)


def _sides(check: Check, record: RunRecord) -> list[str]:
    side = check.get("side", "both")
    names = [s for s in SIDES if s in record.sides] if side == "both" else [side]
    return [s for s in names if s in record.sides]


def _wrap(a: Any) -> Any:
    """Angles to (-pi, pi]."""
    return np.pi - np.mod(np.pi - np.asarray(a), 2.0 * np.pi)


def _worst(err: FloatArray, record: RunRecord, side: str) -> tuple[float, str, float, int] | None:
    """(value, joint name, time, sample index) of the largest entry of (N, 3) ``err``."""
    if err.size == 0 or not np.isfinite(err).any():
        return None
    flat = int(np.nanargmax(err))
    i, j = divmod(flat, err.shape[1])
    return float(err[i, j]), JOINTS[j] if err.shape[1] == 3 else "", float(record.t_s[i]), i


# -- kinematic consistency ----------------------------------------------------------------------


def _max_joint_check(
    record: RunRecord,
    check: Check,
    what: str,
    errors: Callable[[str], tuple[FloatArray, str]],
) -> CheckResult:
    limit = float(check.params["max_rad"]) * DEG
    worst: tuple[float, str, float, str] | None = None
    notes: list[str] = []
    for side in _sides(check, record):
        err, note = errors(side)
        if note:
            notes.append(note)
        w = _worst(err, record, side)
        if w is not None and (worst is None or w[0] > worst[0]):
            worst = (w[0], w[1], w[2], side)
    if worst is None:
        return _fail(check, f"{what}: no samples to compare" + _notes(notes), "deg")
    value_deg = worst[0] * DEG
    passed = value_deg <= limit
    rel = "<=" if passed else ">"
    msg = (
        f"{what}.{worst[3]}: max |{'q_ik' if 'ik' in what else 'q_meas'} - "
        f"{'q_meas' if 'ik' in what else 'q_pred'}| = {value_deg:.3f} deg "
        f"({worst[1]} at t={worst[2]:.3f} s) {rel} limit {limit:g} deg" + _notes(notes)
    )
    return _result(check, value_deg, limit, "deg", passed, msg)


def _notes(notes: Iterable[str]) -> str:
    text = "; ".join(n for n in notes if n)
    return f"; {text}" if text else ""


def ik_consistency(record: RunRecord, check: Check) -> CheckResult:
    """Max over samples and joints of |ik(arm, measured handle pose).q - q_meas| (deg): the
    paper's Fig. 5 comparison. Samples with a non-finite pose or q_meas are skipped; poses the
    IK calls unreachable or singular are compared all the same (its nearest arm) and counted."""

    def errors(side: str) -> tuple[FloatArray, str]:
        s = record.sides[side]
        ok = np.isfinite(s.handle_pose).all(axis=1) & np.isfinite(s.q_meas_rad).all(axis=1)
        err = np.full(s.q_meas_rad.shape, np.nan)
        if not ok.any():
            return err, ""
        res = ik(record.arm, s.handle_pose[ok])
        err[ok] = np.abs(_wrap(res.q - s.q_meas_rad[ok]))
        bad = ~res.ok & (res.code != 3)  # outside the joint range is still a valid answer
        note = ""
        if bad.any():
            first = int(np.flatnonzero(bad)[0])
            t0 = float(record.t_s[ok][first])
            note = (
                f"{side}: IK found {int(bad.sum())} pose(s) {res.reason[first]} "
                f"(first at t={t0:.3f} s)"
            )
        return err, note

    return _max_joint_check(record, check, check.name.split("#")[0].split(".")[0], errors)


def tracking(record: RunRecord, check: Check) -> CheckResult:
    """Max |q_meas - q_pred| (deg) over the samples where the session plan predicts."""

    def errors(side: str) -> tuple[FloatArray, str]:
        s = record.sides[side]
        err = np.full(s.q_meas_rad.shape, np.nan)
        m = s.predicted
        err[m] = np.abs(_wrap(s.q_meas_rad[m] - s.q_pred_rad[m]))
        return err, "" if m.any() else f"{side}: no predicted samples"

    return _max_joint_check(record, check, "tracking", errors)


def fk_check(record: RunRecord, check: Check) -> CheckResult:
    """Max distance (mm) between fk(arm, q_meas)[:2] and the measured handle position."""
    limit_mm = float(check.params["max_m"]) * 1e3
    worst: tuple[float, float, str, FloatArray, FloatArray] | None = None
    for side in _sides(check, record):
        s = record.sides[side]
        ok = np.isfinite(s.handle_pose).all(axis=1) & np.isfinite(s.q_meas_rad).all(axis=1)
        if not ok.any():
            continue
        p = fk(record.arm, s.q_meas_rad[ok])[:, :2]
        d = np.hypot(*(p - s.handle_pose[ok, :2]).T)
        i = int(np.argmax(d))
        if worst is None or d[i] > worst[0]:
            worst = (float(d[i]), float(record.t_s[ok][i]), side, p[i], s.handle_pose[ok][i, :2])
    if worst is None:
        return _fail(check, "fk: no samples with joint angles and a handle pose", "mm")
    d_mm = worst[0] * 1e3
    passed = d_mm <= limit_mm
    rel = "<=" if passed else ">"
    fx, fy = worst[3] * 1e3
    mx, my = worst[4] * 1e3
    msg = (
        f"fk.{worst[2]}: max |fk(q_meas) - handle| = {d_mm:.3f} mm at t={worst[1]:.3f} s "
        f"(fk ({fx:.1f}, {fy:.1f}) mm, measured ({mx:.1f}, {my:.1f}) mm) {rel} limit "
        f"{limit_mm:g} mm"
    )
    return _result(check, d_mm, limit_mm, "mm", passed, msg)


# -- the crawl's timing --------------------------------------------------------------------------


def _stretch_starts(mask: BoolArray) -> list[int]:
    return [int(i) for i in np.flatnonzero(mask & ~np.r_[False, mask[:-1]])]


def full_speed_mask(record: RunRecord) -> BoolArray:
    """Samples of the sessions at full speed: predicted (on both sides), at least
    ``limits.ramp_s`` after the start of the prediction (the plan's start ramp; an approach move
    before it is no crawl), and RUNNING in the controller timeline (the stop ramp is STOPPING).
    Without predictions, RUNNING less the ramp; without a timeline, the predictions less both
    ramps."""
    t = record.t_s
    ramp = record.limits.ramp_s
    pred = np.ones(len(t), dtype=bool)
    for s in record.sides.values():
        pred &= s.predicted
    states = states_at_samples(record)
    running = states == int(State.RUNNING)
    have_tl = bool(len(record.timeline))
    base = pred if pred.any() else running
    mask = np.zeros(len(t), dtype=bool)
    starts = _stretch_starts(base)
    for k, i in enumerate(starts):
        j = starts[k + 1] if k + 1 < len(starts) else len(t)
        seg = np.zeros(len(t), dtype=bool)
        seg[i:j] = base[i:j]
        seg &= t >= t[i] + ramp
        if not have_tl:
            last = i + int(np.flatnonzero(base[i:j])[-1])
            seg &= t <= t[last] - ramp
        mask |= seg
    if have_tl:
        mask &= running
    return mask


#: period / phase: harmonics fitted with the fundamental. 1: a pure sine. More harmonics make
#: the fit ill-conditioned over the less-than-one-period windows of a one-repetition session.
HARMONICS = 1


def _sine_fit(t: FloatArray, x: FloatArray, omega: float) -> tuple[complex, float]:
    """Least squares x = a + sum_h Re(z_h e^{i h omega t}), h = 1..HARMONICS:
    (z_1, residual rms)."""
    cols = [np.ones_like(t)]
    for h in range(1, HARMONICS + 1):
        cols += [np.cos(h * omega * t), np.sin(h * omega * t)]
    a = np.column_stack(cols)
    coef, *_ = np.linalg.lstsq(a, x, rcond=None)
    res = x - a @ coef
    return complex(coef[1], -coef[2]), float(np.sqrt(np.mean(res * res)))


def fit_period(t: FloatArray, x: FloatArray, lo_s: float, hi_s: float) -> float:
    """Period (s) in [lo_s, hi_s] of the sinusoid that best fits ``x(t)`` (least squares)."""
    t = t - t[0]
    span = max(float(t[-1]), 1e-9)
    step = max(1, len(t) // 3000)
    tc, xc = t[::step], x[::step]
    f_lo, f_hi = 1.0 / hi_s, 1.0 / lo_s
    n = int(min(max(40.0 * span * (f_hi - f_lo), 50), 20000))
    freqs = np.linspace(f_lo, f_hi, n)
    res = np.array([_sine_fit(tc, xc, 2 * math.pi * f)[1] for f in freqs])
    k = int(np.argmin(res))
    a, b = freqs[max(k - 1, 0)], freqs[min(k + 1, n - 1)]
    g = (math.sqrt(5.0) - 1.0) / 2.0
    c, d = b - g * (b - a), a + g * (b - a)
    fc, fd = _sine_fit(t, x, 2 * math.pi * c)[1], _sine_fit(t, x, 2 * math.pi * d)[1]
    for _ in range(60):
        if fc < fd:
            b, d, fd = d, c, fc
            c = b - g * (b - a)
            fc = _sine_fit(t, x, 2 * math.pi * c)[1]
        else:
            a, c, fc = c, d, fd
            d = a + g * (b - a)
            fd = _sine_fit(t, x, 2 * math.pi * d)[1]
    return 1.0 / (0.5 * (a + b))


def _shoulder_window(record: RunRecord) -> tuple[FloatArray, dict[str, FloatArray]] | None:
    m = full_speed_mask(record)
    for s in record.sides.values():
        m &= np.isfinite(s.q_meas_rad[:, 0])
    if m.sum() < 10 or record.t_s[m][-1] - record.t_s[m][0] < 1.0:
        return None
    return record.t_s[m], {n: s.q_meas_rad[m, 0] for n, s in record.sides.items()}


def period(record: RunRecord, check: Check) -> CheckResult:
    """Period (s) of the measured shoulder angle (left side, else the first) over the full-speed
    part, by a least-squares sinusoid fit (HARMONICS) between half and twice the expected
    period; value is |measured - expected|. A swing far from a sine (a wrong joint mapping)
    over less than one period biases it: such a run fails here too."""
    expected, tol = float(check.params["expected_s"]), float(check.params["tol_s"])
    win = _shoulder_window(record)
    if win is None:
        return _fail(check, "period: no full-speed crawl (RUNNING for > ramp + 1 s)", "s")
    t, x = win
    side = "left" if "left" in x else next(iter(x))
    p = fit_period(t, x[side], 0.5 * expected, 2.0 * expected)
    err = abs(p - expected)
    passed = err <= tol
    msg = (
        f"period ({side} shoulder): {p:.4f} s, expected {expected:g} +/- {tol:g} s "
        f"(off by {err:.4f} s, over {t[-1] - t[0]:.1f} s at full speed)"
    )
    return _result(check, err, tol, "s", passed, msg)


def phase(record: RunRecord, check: Check) -> CheckResult:
    """Phase (deg) of the right shoulder behind the left, from the fundamental's complex
    amplitude (least-squares sinusoid at the left shoulder's fitted period) over the full-speed
    part: 0 in synchronous mode, 180 alternating; value is the wrapped |phase - expected|."""
    expected = float(check.params["expected_rad"]) * DEG
    tol = float(check.params["tol_rad"]) * DEG
    win = _shoulder_window(record)
    if win is None or not {"left", "right"} <= set(win[1]):
        return _fail(check, "phase: no full-speed crawl of both sides", "deg")
    t, x = win
    tt = t - t[0]
    span = float(tt[-1])
    p = fit_period(tt, x["left"], 1.0, max(4.0 * span, 2.0))
    omega = 2 * math.pi / p
    zl, _ = _sine_fit(tt, x["left"], omega)
    zr, _ = _sine_fit(tt, x["right"], omega)
    if abs(zl) < 1e-9 or abs(zr) < 1e-9:
        still = "left" if abs(zl) < 1e-9 else "right"
        return _fail(check, f"phase: the {still} shoulder does not move", "deg")
    ph = math.degrees(math.atan2((zl * zr.conjugate()).imag, (zl * zr.conjugate()).real))
    err = abs(float(_wrap(math.radians(ph - expected)))) * DEG
    passed = err <= tol
    mode = {0.0: "synchronous", 180.0: "alternating"}
    got = (
        "in phase (synchronous)"
        if abs(ph) < 30
        else ("in anti-phase (alternating)" if abs(abs(ph) - 180) < 30 else f"{ph:.1f} deg apart")
    )
    want = mode.get(abs(expected) % 360, f"{expected:g} deg")
    msg = (
        f"phase: right shoulder {ph:.2f} deg behind the left ({got}), expected {expected:g} "
        f"+/- {tol:g} deg ({want}); amplitudes {abs(zl) * DEG:.1f} / {abs(zr) * DEG:.1f} deg, "
        f"period {p:.2f} s"
    )
    return _result(check, err, tol, "deg", passed, msg)


def cycle_count(record: RunRecord, check: Check) -> CheckResult:
    """Completed crawl cycles: the largest CycleCount of the controller timeline."""
    expected = int(check.params["expected"])
    tl = record.timeline
    if not len(tl):
        return _fail(check, "cycle_count: no Controller_State frame received", "cycles")
    got = int(tl.cycle_count.max())
    last = int(tl.cycle_count[-1])
    passed = got == expected
    msg = f"cycle_count: controller reported {got} completed cycle(s), expected {expected}"
    if last != got:
        msg += f" (last frame says {last})"
    return _result(check, got, expected, "cycles", passed, msg)


# -- limits --------------------------------------------------------------------------------------


MOVING_STATES = (State.SETUP, State.RUNNING, State.STOPPING)


def states_at_samples(record: RunRecord) -> IntArray:
    """The controller state in force at each sample (the last Controller_State; -1 before)."""
    tl = record.timeline
    if not len(tl):
        return np.full(len(record.t_s), -1, dtype=np.int64)
    idx = np.searchsorted(tl.t_s, record.t_s, side="right") - 1
    return np.asarray(np.where(idx >= 0, tl.state[np.clip(idx, 0, None)], -1), dtype=np.int64)


def range_of_motion(record: RunRecord, check: Check) -> CheckResult:
    """q_meas inside ROM n machine range where a session is predicted, and inside the machine's
    joint ranges wherever else the machine moves the arm (controller in setup, running or
    stopping), within ``tol_deg`` (default ROM_TOL_DEFAULT_DEG when 0 or absent: physics
    overshoots a little); value is the worst excursion beyond the range (deg). Samples where
    the machine does not move the arm (idle, ready, fault, e-stop) are not judged."""
    tol_rad = float(check.params.get("tol_rad") or 0.0)
    tol = tol_rad * DEG if tol_rad > 0 else ROM_TOL_DEFAULT_DEG
    lim = record.limits
    machine, allowed = lim.machine_range_rad, lim.allowed_rad
    worst: tuple[float, str, str, float, float, FloatArray] | None = None
    n_out = 0
    moving = np.isin(states_at_samples(record), [int(x) for x in MOVING_STATES])
    for side in _sides(check, record):
        s = record.sides[side]
        q = s.q_meas_rad
        ok = np.asarray(np.isfinite(q).all(axis=1)) & (moving | s.predicted)
        bounds = np.where(s.predicted[:, None, None], allowed[None], machine[None])
        below = bounds[:, :, 0] - q
        above = q - bounds[:, :, 1]
        exc = np.where(ok[:, None], np.maximum(below, above), -np.inf)
        n_out += int((exc * DEG > tol).any(axis=1).sum())
        if not np.isfinite(exc).any():
            continue
        flat = int(np.argmax(exc))
        i, j = divmod(flat, 3)
        if worst is None or exc[i, j] > worst[0]:
            worst = (
                float(exc[i, j]),
                side,
                JOINTS[j],
                float(record.t_s[i]),
                float(q[i, j]),
                bounds[i, j],
            )
    if worst is None:
        return _fail(check, "range_of_motion: no measured joint angles", "deg")
    exc_deg = max(worst[0] * DEG, 0.0)
    passed = exc_deg <= tol
    lo, hi = (float(b) * DEG for b in worst[5])
    where = f"{worst[1]} {worst[2]} {worst[4] * DEG:.2f} deg at t={worst[3]:.3f} s"
    if worst[0] > 0:
        msg = (
            f"range_of_motion: {where} is {exc_deg:.2f} deg outside [{lo:.1f}, {hi:.1f}] deg "
            f"({'>' if not passed else '<='} tolerance {tol:g} deg; {n_out} sample(s) out)"
        )
    else:
        msg = (
            f"range_of_motion: inside; closest to a limit: {where}, {-worst[0] * DEG:.2f} deg "
            f"inside [{lo:.1f}, {hi:.1f}] deg"
        )
    return _result(check, exc_deg, tol, "deg", passed, msg)


def velocity_limit(record: RunRecord, check: Check) -> CheckResult:
    """Joint speeds (differences of q_meas over VELOCITY_SPAN_S, while that side's drives are
    enabled: an unpowered arm is not the drives' doing) never above the joint velocity limit
    times (1 + tol_pct/100); the tail stage's speed likewise when its limit is known. Value:
    the worst speed as a percentage of its limit."""
    tol_pct = float(check.params.get("tol_pct") or 0.0)
    lim = record.limits
    t = record.t_s
    if len(t) < 2:
        return _fail(check, "velocity_limit: fewer than two samples", "%")
    k = max(1, int(round(VELOCITY_SPAN_S / max(record.dt_s, 1e-9))))
    k = min(k, len(t) - 1)
    dt = t[k:] - t[:-k]
    candidates: list[tuple[float, str, float, float, float]] = []  # pct, what, t, speed, limit
    vmax = lim.joint_velocity_limit_rad_s
    if np.isfinite(vmax).any():
        for side, s in record.sides.items():
            v = np.abs(s.q_meas_rad[k:] - s.q_meas_rad[:-k]) / dt[:, None]
            powered = s.drives_enabled[k:] & s.drives_enabled[:-k]
            v = np.where(powered[:, None], v, np.nan)
            share = np.where(np.isfinite(vmax)[None], v / vmax[None] * 100.0, np.nan)
            if np.isfinite(share).any():
                flat = int(np.nanargmax(share))
                i, j = divmod(flat, 3)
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
            candidates.append(
                (float(v[i] / tv * 100.0), "tail stage", float(t[i + k]), float(v[i]), tv)
            )
    if not candidates:
        return _fail(check, "velocity_limit: the record has no velocity limit to check", "%")
    pct, what, tw, speed, limit = max(candidates)
    allowed = 100.0 + tol_pct
    passed = pct <= allowed
    rel = "<=" if passed else ">"
    msg = (
        f"velocity_limit: {what} {speed * DEG:.1f} deg/s at t={tw:.3f} s = {pct:.1f}% of its "
        f"{limit * DEG:.1f} deg/s limit {rel} {allowed:g}%"
    )
    return _result(check, pct, allowed, "%", passed, msg)


# -- the tail stage ------------------------------------------------------------------------------


def _rest(t: FloatArray, x: FloatArray, band: float) -> BoolArray:
    """Samples where ``x`` moved less than ``band`` over the last REST_WINDOW_S."""
    dt = float(np.median(np.diff(t))) if len(t) > 1 else 1.0
    k = max(1, int(round(REST_WINDOW_S / dt)))
    out = np.zeros(len(x), dtype=bool)
    if len(x) > k:
        out[k:] = np.abs(x[k:] - x[:-k]) < band
    return out & np.isfinite(x)


def bend_angle(record: RunRecord, check: Check) -> CheckResult:
    """The stage holds the target: every still stretch (at rest for >= BEND_HOLD_MIN_S) beyond
    half the target is within tol of +target or -target (the bend plan mirrors it), and there
    is at least one. Value: the worst |held - target| (deg)."""
    target = float(check.params["target_rad"])
    tol = float(check.params["tol_rad"]) * DEG
    t, x = record.t_s, record.tail.true_rad
    if not np.isfinite(x).any():
        return _fail(check, "bend_angle: no tail stage angle in the record", "deg")
    rest = _rest(t, x, BEND_REST_RAD) & (np.abs(x) >= 0.5 * abs(target))
    holds: list[tuple[float, float, float]] = []  # start, duration, held angle
    i = 0
    while i < len(x):
        if not rest[i]:
            i += 1
            continue
        j = i
        while j + 1 < len(x) and rest[j + 1]:
            j += 1
        if t[j] - t[i] >= BEND_HOLD_MIN_S:
            holds.append((float(t[i]), float(t[j] - t[i]), float(np.median(x[i : j + 1]))))
        i = j + 1
    if not holds:
        peak = float(np.nanmax(np.abs(x))) * DEG
        short = abs(target) * DEG - peak
        return _result(
            check,
            abs(short),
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
    passed = err <= tol and sign_ok
    msg = (
        f"bend_angle: worst hold {held * DEG:.3f} deg for {dur:.2f} s from t={start:.3f} s, "
        f"target {target * DEG:g} +/- {tol:g} deg ({len(holds)} hold(s))"
    )
    if not sign_ok:
        msg += f"; the first hold bends the wrong way ({first * DEG:.2f} deg)"
    return _result(check, err, tol, "deg", passed, msg)


def lost_steps(record: RunRecord, check: Check) -> CheckResult:
    """|reported - true| stage angle in full motor steps, at rest (the status frame lags in
    motion), rounded, with deviations inside LOST_STEPS_BAND counted as none."""
    limit = int(check.params["max_steps"])
    spr = record.limits.tail_steps_per_rad
    if not math.isfinite(spr):
        return _fail(check, "lost_steps: the record has no tail steps per radian", "steps")
    t, true, rep = record.t_s, record.tail.true_rad, record.tail.reported_rad
    ok = np.isfinite(true) & np.isfinite(rep)
    if not ok.any():
        return _fail(check, "lost_steps: no tail angles (true and reported) in the record", "steps")
    band = REST_STEPS / spr
    rest = _rest(t, true, band) & _rest(t, rep, band) & ok
    note = ""
    if not rest.any():
        rest = np.zeros(len(t), dtype=bool)
        rest[np.flatnonzero(ok)[-1]] = True
        note = " (the stage never rested; last sample)"
    dev = np.abs(rep - true) * spr
    dev = np.where(rest, dev, 0.0)
    i = int(np.argmax(dev))
    lost = 0 if dev[i] <= LOST_STEPS_BAND else int(math.floor(dev[i] + 0.5))
    passed = lost <= limit
    msg = (
        f"lost_steps: {lost} step(s): reported {rep[i] * DEG:.4f} deg vs true "
        f"{true[i] * DEG:.4f} deg at t={t[i]:.3f} s ({dev[i]:.2f} full steps), limit {limit}" + note
    )
    return _result(check, lost, limit, "steps", passed, msg)


# -- safety reactions ----------------------------------------------------------------------------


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


def _stop_index(record: RunRecord, start: int) -> tuple[int | None, str]:
    """First sample >= start from which the handles are still or the drives off (sustained)."""
    t = record.t_s
    speed = np.zeros(len(t))
    enabled = np.zeros(len(t), dtype=bool)
    for s in record.sides.values():
        speed = np.maximum(speed, np.nan_to_num(s.handle_speed_m_s, nan=np.inf))
        enabled |= s.drives_enabled
    still = speed < STILL_SPEED_M_S
    i_still = _sustained(still, t, start, STILL_HOLD_S)
    i_off = _sustained(~enabled, t, start, STILL_HOLD_S)
    found = [
        (i, why)
        for i, why in ((i_off, "drives disabled"), (i_still, "handles still"))
        if i is not None
    ]
    if not found:
        return None, ""
    return min(found)


def _events_for(record: RunRecord, event: str) -> list[Event]:
    kinds = REACTION_EVENT_KINDS[event]
    evs = record.events_of(*kinds)
    if event == "force_cap" and not evs and math.isfinite(record.limits.force_cap_N):
        evs = force_cap_events(record.t_s, record.sides, record.limits.force_cap_N)
    return evs


def reaction(record: RunRecord, check: Check) -> CheckResult:
    """Time (ms) from the event to the machine stopping.

    estop, drive_fault, bus_fault: to the handles being still (both grips slower than
    STILL_SPEED_M_S for STILL_HOLD_S) or every servo drive disabled, whichever comes first, and
    (with a controller timeline) to the controller reporting REACTION_STATES (estop_latched for
    the e-stop: the plant cuts the drive power by itself, so only this shows the firmware saw
    it), whichever is later.
    heartbeat_loss, force_cap (a controlled stop along the plan's ramp): to the controller
    reporting the stop (Controller_State stopping, fault or estop_latched) or the stop itself,
    and the handles must then be still within ``limits.ramp_s`` + STOP_RAMP_MARGIN_S.
    Every occurrence of the event is judged; the value is the slowest.
    """
    event = str(check.params["event"])
    limit_ms = float(check.params["max_s"]) * 1e3
    evs = _events_for(record, event)
    if not evs:
        kinds = "/".join(REACTION_EVENT_KINDS[event])
        return _fail(check, f"reaction.{event}: no {kinds} event in the record", "ms")
    t = record.t_s
    tl = record.timeline
    worst: tuple[float, str, str] | None = None
    failed = ""
    for ev in evs:
        start = int(np.searchsorted(t, ev.t_s, side="left"))
        i_stop, why = _stop_index(record, start)
        t_stop = float(t[i_stop]) if i_stop is not None else math.inf
        t_react, how = t_stop, why
        if event in CONTROLLED_STOP_EVENTS and len(tl):
            k = int(np.searchsorted(tl.t_s, ev.t_s, side="left"))
            stops = [j for j in range(k, len(tl)) if tl.state[j] in [int(s) for s in STOP_STATES]]
            if stops and tl.t_s[stops[0]] < t_react:
                j = stops[0]
                t_react = float(tl.t_s[j])
                how = f"controller reported {State(int(tl.state[j])).name.lower()}"
                allowance = record.limits.ramp_s + STOP_RAMP_MARGIN_S
                if t_stop - t_react > allowance:
                    end = f"{t_stop - ev.t_s:.2f} s after" if math.isfinite(t_stop) else "never,"
                    failed = (
                        f"{how} {(t_react - ev.t_s) * 1e3:.0f} ms after {ev.kind} at "
                        f"t={ev.t_s:.3f} s, but the handles stopped {end} "
                        f"(allowed: the {record.limits.ramp_s:g} s ramp + "
                        f"{STOP_RAMP_MARGIN_S:g} s)"
                    )
        if event not in CONTROLLED_STOP_EVENTS and len(tl) and math.isfinite(t_react):
            want = [int(x) for x in REACTION_STATES[event]]
            k = int(np.searchsorted(tl.t_s, ev.t_s, side="left"))
            hits = [j for j in range(k, len(tl)) if tl.state[j] in want]
            names = " or ".join(State(w).name.lower() for w in want)
            if not hits and (t_react - ev.t_s) * 1e3 <= limit_ms:
                failed = (
                    f"the machine stopped ({how} {(t_react - ev.t_s) * 1e3:.0f} ms after "
                    f"{ev.kind} at t={ev.t_s:.3f} s) but the controller never reported "
                    f"{names}{_controller_change(record, ev.t_s)}"
                )
            elif hits and tl.t_s[hits[0]] > t_react:
                t_react = float(tl.t_s[hits[0]])
                how = f"{how} and the controller reported {names}"
        delay_ms = (t_react - ev.t_s) * 1e3
        if not math.isfinite(delay_ms):
            peak = _speed_after(record, start)
            state = _state_after(record, ev.t_s)
            failed = (
                f"no stop after {ev.kind} at t={ev.t_s:.3f} s: {t[-1] - ev.t_s:.2f} s later the "
                f"handles still move ({peak * 1e3:.0f} mm/s at the end), drives enabled"
                f"{state}"
            )
            delay_ms = (t[-1] - ev.t_s) * 1e3
            how = "no stop"
        desc = f"{how} {delay_ms:.0f} ms after {ev.kind} at t={ev.t_s:.3f} s"
        if not how.startswith("controller"):
            desc += _controller_change(record, ev.t_s)
        extra = ""
        if delay_ms > limit_ms and math.isfinite(t_react):
            extra = _meanwhile(record, ev.t_s, t_react)
        if worst is None or delay_ms > worst[0]:
            worst = (delay_ms, desc, extra)
    assert worst is not None
    passed = worst[0] <= limit_ms and not failed
    rel = "<=" if worst[0] <= limit_ms else ">"
    msg = f"reaction.{event}: {worst[1]} {rel} limit {limit_ms:g} ms{worst[2]}"
    if failed:
        msg = f"reaction.{event}: {failed}"
    return _result(check, worst[0], limit_ms, "ms", passed, msg)


def _controller_change(record: RunRecord, t_s: float) -> str:
    """`` (controller running -> estop_latched at +12 ms)``: its first state change after t_s."""
    tl = record.timeline
    i = tl.index_at(t_s)
    if i < 0 or i + 1 >= len(tl):
        return ""
    later = np.flatnonzero(tl.state[i + 1 :] != tl.state[i])
    if not later.size:
        return f" (controller stays {State(int(tl.state[i])).name.lower()})"
    j = i + 1 + int(later[0])
    a, b = (State(int(tl.state[k])).name.lower() for k in (i, j))
    return f" (controller {a} -> {b} at +{(tl.t_s[j] - t_s) * 1e3:.0f} ms)"


def _meanwhile(record: RunRecord, t0: float, t1: float) -> str:
    """What the handles and drives did between the event and the (late) stop."""
    m = (record.t_s >= t0) & (record.t_s < t1)
    if not m.any():
        return ""
    peak = max(float(np.nanmax(s.handle_speed_m_s[m], initial=0.0)) for s in record.sides.values())
    on = all(bool(s.drives_enabled[m].all()) for s in record.sides.values())
    drives = "the drives stayed enabled" if on else "some drives were disabled"
    return f"; until then the handles kept moving at up to {peak * 1e3:.0f} mm/s, {drives}"


def _speed_after(record: RunRecord, start: int) -> float:
    v = 0.0
    for s in record.sides.values():
        tail = s.handle_speed_m_s[max(start, len(record.t_s) - 5) :]
        if tail.size:
            v = max(v, float(np.nanmax(tail)))
    return v


def _state_after(record: RunRecord, t_s: float) -> str:
    tl = record.timeline
    if not len(tl):
        return ""
    return f"; controller state {State(int(tl.state[-1])).name.lower()} at the end"


# -- the bus -------------------------------------------------------------------------------------


def fault_windows(record: RunRecord, message: str | None = None) -> list[tuple[float, float]]:
    """Deliberate fault windows (bus faults, heartbeat losses) that concern ``message``:
    [start, end + FAULT_WINDOW_MARGIN_S]; an end missing means to the end of the record."""
    t_end = float(record.t_s[-1]) if len(record.t_s) else math.inf
    out: list[tuple[float, float]] = []
    pairs = ((BUS_FAULT_START, BUS_FAULT_END), (HEARTBEAT_LOSS_START, HEARTBEAT_LOSS_END))
    for start_kind, end_kind in pairs:
        ends = record.events_of(end_kind)
        for ev in record.events_of(start_kind):
            if message is not None and not _concerns(record, ev, message):
                continue
            later = [e.t_s for e in ends if e.t_s >= ev.t_s and _same_fault(e, ev)]
            end = min(later) if later else max(t_end, ev.t_s)
            out.append((ev.t_s, end + FAULT_WINDOW_MARGIN_S))
    return out


def _same_fault(a: Event, b: Event) -> bool:
    keys = ("fault", "message", "node")
    return all(a.info.get(k) == b.info.get(k) for k in keys)


def _concerns(record: RunRecord, ev: Event, message: str) -> bool:
    msg, node = ev.info.get("message"), ev.info.get("node")
    if msg:
        return bool(msg == message)
    if node:
        if node.lower() == "hmi" and ev.kind == HEARTBEAT_LOSS_START:
            node = "HMI"
        sender = record.senders.get(message)
        if ev.kind == HEARTBEAT_LOSS_START:
            return bool(sender == node and message.endswith("Heartbeat"))
        return sender is None or sender == node
    return True


def _in_windows(t: FloatArray, windows: list[tuple[float, float]]) -> BoolArray:
    out = np.zeros(len(t), dtype=bool)
    for a, b in windows:
        out |= (t >= a) & (t <= b)
    return out


def cycle_times(record: RunRecord, check: Check) -> CheckResult:
    """Every interval between consecutive frames of a message with a GenMsgCycleTime is within
    +/- tol_pct of it (CyclicAndOnChange messages: not longer only). Ignored: intervals starting
    in the first CYCLE_IGNORE_START_S, and intervals overlapping a fault window of the message
    (bus fault, heartbeat loss; widened by FAULT_WINDOW_MARGIN_S and two cycles). Messages the
    controller sends must be seen. Value: the worst deviation in % of the cycle time."""
    tol = float(check.params["tol_pct"])
    if not record.cycle_s:
        return _fail(check, "cycle_times: the record has no DBC cycle times", "%")
    t0 = float(record.t_s[0]) if len(record.t_s) else 0.0
    worst: tuple[float, str, float, float, float] | None = None  # pct, msg, t, dt, cycle
    n_bad = n_total = 0
    bad_msgs: dict[str, int] = {}
    missing: list[str] = []
    means: dict[str, float] = {}
    for name, cycle in sorted(record.cycle_s.items()):
        times = record.frames.get(name)
        if times is None or len(times) < 2:
            if record.senders.get(name) == "Controller":
                missing.append(name)
            continue
        a, b = times[:-1], times[1:]
        dt = b - a
        keep = a >= t0 + CYCLE_IGNORE_START_S
        for ws, we in fault_windows(record, name):
            keep &= ~((b >= ws) & (a <= we + 2 * cycle))
        if not keep.any():
            continue
        dt = dt[keep]
        means[name] = float(dt.mean())
        dev = (dt - cycle) / cycle * 100.0
        if record.send_type.get(name) == "CyclicAndOnChange":
            dev = np.maximum(dev, 0.0)
        bad = np.abs(dev) > tol
        n_total += int(dt.size)
        if bad.any():
            n_bad += int(bad.sum())
            bad_msgs[name] = int(bad.sum())
        i = int(np.argmax(np.abs(dev)))
        if worst is None or abs(dev[i]) > abs(worst[0]):
            worst = (float(dev[i]), name, float(a[keep][i]), float(dt[i]), cycle)
    if worst is None and not missing:
        return _fail(check, "cycle_times: no cyclic message received twice", "%")
    passed = n_bad == 0 and not missing
    parts: list[str] = []
    value = 0.0
    if worst is not None:
        pct, name, tw, dtw, cyc = worst
        value = abs(pct)
        parts.append(
            f"worst {name}: interval {dtw * 1e3:.2f} ms at t={tw:.3f} s vs its "
            f"{cyc * 1e3:g} ms cycle ({pct:+.1f}%, limit +/-{tol:g}%, mean "
            f"{means[name] * 1e3:.2f} ms)"
        )
    if bad_msgs:
        top = ", ".join(f"{k} ({v})" for k, v in sorted(bad_msgs.items(), key=lambda kv: -kv[1]))
        parts.append(f"{n_bad} of {n_total} intervals out of tolerance in: {top}")
    if missing:
        parts.append(f"never received (sent by the controller): {', '.join(missing)}")
    return _result(check, value, tol, "%", passed, "cycle_times: " + "; ".join(parts))


def e2e(record: RunRecord, check: Check) -> CheckResult:
    """End-to-end protection: zero CRC/counter rejections (E2E_KINDS) at the bench side outside
    the injected-fault windows, and every injected E2E fault (corrupt, bad_crc,
    freeze_counter) caught: by the controller (fault e2e after the injection) or by the bench
    side (a rejection inside the fault window). Value: the unexpected rejections."""
    rej = [r for r in record.rejections if r.kind in E2E_KINDS]
    unexpected = [
        r for r in rej if not _in_windows(np.array([r.t_s]), fault_windows(record, r.message))[0]
    ]
    problems: list[str] = []
    if unexpected:
        by: dict[tuple[str, str], int] = {}
        for r in unexpected:
            by[(r.message, r.kind)] = by.get((r.message, r.kind), 0) + 1
        top = ", ".join(f"{m} {k} x{n}" for (m, k), n in sorted(by.items(), key=lambda x: -x[1]))
        problems.append(
            f"{len(unexpected)} frame(s) failed the E2E check outside any injected fault, "
            f"first {unexpected[0].message} ({unexpected[0].kind}) at t={unexpected[0].t_s:.3f} s"
            f": {top}"
        )
    counted = sum(record.rx_rejected.get(k, 0) for k in E2E_KINDS)
    if record.rx_rejected and counted < len(rej):
        problems.append(f"RxStats counted {counted} E2E rejections, the frames {len(rej)}")
    caught = 0
    tl = record.timeline
    for ev in record.events_of(BUS_FAULT_START):
        if ev.info.get("fault") not in E2E_FAULTS:
            continue
        what = f"{ev.info.get('fault')} {ev.info.get('message') or ev.info.get('node') or 'all'}"
        wins = [w for w in fault_windows(record, ev.info.get("message")) if w[0] == ev.t_s]
        at_bench = any(_in_windows(np.array([r.t_s]), wins)[0] for r in rej)
        at_controller = bool(((tl.t_s >= ev.t_s) & (tl.fault == int(FaultCode.E2E))).any())
        if at_bench or at_controller:
            caught += 1
            continue
        last = FaultCode(int(tl.fault[-1])).name.lower() if len(tl) else "unknown"
        problems.append(
            f"injected {what} ({ev.info.get('direction', 'tx')}) at t={ev.t_s:.3f} s not "
            f"caught: the controller never reported fault e2e (last fault {last}) and the "
            f"bench rejected none of its frames"
        )
    passed = not problems
    if passed:
        msg = (
            f"e2e: no unexpected CRC/counter rejection ({len(rej)} inside fault windows); "
            f"{caught} injected E2E fault(s) caught"
        )
    else:
        msg = "e2e: " + "; ".join(problems)
    return _result(check, len(unexpected), 0, "frames", passed, msg)


def bus_load(record: RunRecord, check: Check) -> CheckResult:
    """Peak of the sliding-window bus load samples (else the whole-run mean) <= max_pct."""
    limit = float(check.params["max_pct"])
    if record.bus_load_pct.size:
        i = int(np.nanargmax(record.bus_load_pct))
        value = float(record.bus_load_pct[i])
        what = f"peak {value:.1f}% at t={float(record.bus_load_t_s[i]):.3f} s"
        if math.isfinite(record.bus_load_mean_pct):
            what += f" (mean {record.bus_load_mean_pct:.1f}%)"
    elif math.isfinite(record.bus_load_mean_pct):
        value = record.bus_load_mean_pct
        what = f"mean {value:.1f}%"
    else:
        return _fail(check, "bus_load: the record has no bus load", "%")
    passed = value <= limit
    rel = "<=" if passed else ">"
    return _result(check, value, limit, "%", passed, f"bus_load: {what} {rel} limit {limit:g}%")


def final_state(record: RunRecord, check: Check) -> CheckResult:
    """The last Controller_State frame's state and fault equal the expected ones."""
    tl = record.timeline
    if not len(tl):
        return _fail(check, "final_state: no Controller_State frame received")
    state, fault = State(int(tl.state[-1])), FaultCode(int(tl.fault[-1]))
    want_state: State | None = check.get("state")
    want_fault: FaultCode | None = check.get("fault")
    wrong: list[str] = []
    if want_state is not None and state != want_state:
        wrong.append(f"state {state.name.lower()}, expected {State(want_state).name.lower()}")
    if want_fault is not None and fault != want_fault:
        wrong.append(f"fault {fault.name.lower()}, expected {FaultCode(want_fault).name.lower()}")
    at = f"at t={float(tl.t_s[-1]):.3f} s"
    if wrong:
        msg = f"final_state: {'; '.join(wrong)} ({at})"
        refused = record.refusals[-3:]
        if refused:
            from bench.controller.states import Command, Reject

            msg += "; last refusals: " + ", ".join(
                f"{Command(r.command).name.lower()} -> {Reject(r.reason).name.lower()} "
                f"(t={r.t_s:.3f} s)"
                for r in refused
            )
        return _result(check, None, None, "", False, msg)
    return _result(
        check,
        None,
        None,
        "",
        True,
        f"final_state: {state.name.lower()}, fault {fault.name.lower()} ({at})",
    )


# -- pure kinematics -----------------------------------------------------------------------------


def _reference_quintic(qa: FloatArray, qb: FloatArray, t: FloatArray) -> FloatArray:
    """Quintic with zero boundary velocity and acceleration, solved from its six conditions."""
    big_t = float(t[-1])
    m = np.array(
        [
            [1, 0, 0, 0, 0, 0],
            [0, 1, 0, 0, 0, 0],
            [0, 0, 2, 0, 0, 0],
            [1, big_t, big_t**2, big_t**3, big_t**4, big_t**5],
            [0, 1, 2 * big_t, 3 * big_t**2, 4 * big_t**3, 5 * big_t**4],
            [0, 0, 2, 6 * big_t, 12 * big_t**2, 20 * big_t**3],
        ],
        dtype=np.float64,
    )
    rhs = np.zeros((6, len(qa)))
    rhs[0], rhs[3] = qa, qb
    coef = np.linalg.solve(m, rhs)
    powers = np.vander(t, 6, increasing=True)
    return np.asarray(powers @ coef, dtype=np.float64)


def jtraj_case(record: RunRecord, check: Check) -> CheckResult:
    """The paper's jtraj(qa, qb, 0:step:duration): bench.kinematics.jtraj against a quintic
    solved here from its boundary conditions, exact end points, zero boundary velocity and
    acceleration (JTRAJ_BOUNDARY_TOL), and a finite handle path fk(arm, q[:, arm_joints]).
    Value: the largest joint-angle deviation (deg)."""
    qa = np.asarray(check.params["qa_rad"], dtype=np.float64)
    qb = np.asarray(check.params["qb_rad"], dtype=np.float64)
    duration = float(check.params["duration_s"])
    samples = int(check.params.get("samples") or round(duration / check.params["step_s"]) + 1)
    tol = float(check.params["tol_rad"]) * DEG
    arm_joints = list(check.params.get("arm_joints") or (0, 1, 2))
    t = np.linspace(0.0, duration, samples)
    q, qd, qdd = jtraj(qa, qb, t)
    ref = _reference_quintic(qa, qb, t)
    dev = float(np.max(np.abs(q - ref))) * DEG
    ends = max(float(np.max(np.abs(q[0] - qa))), float(np.max(np.abs(q[-1] - qb)))) * DEG
    vel = max(float(np.max(np.abs(qd[0]))), float(np.max(np.abs(qd[-1]))))
    acc = max(float(np.max(np.abs(qdd[0]))), float(np.max(np.abs(qdd[-1]))))
    path = fk(record.arm, q[:, arm_joints])
    problems = []
    value = max(dev, ends)
    if q.shape != (samples, len(qa)):
        problems.append(f"jtraj gave {q.shape[0]} samples, expected {samples}")
    if dev > tol:
        problems.append(f"differs from the quintic by {dev:.3g} deg")
    if ends > tol:
        problems.append(f"misses an end point by {ends:.3g} deg")
    if vel > JTRAJ_BOUNDARY_TOL:
        problems.append(f"boundary velocity {vel:.3g} rad/s")
    if acc > JTRAJ_BOUNDARY_TOL:
        problems.append(f"boundary acceleration {acc:.3g} rad/s^2")
    if not np.isfinite(path).all():
        problems.append("the handle path is not finite")
    p0, p1 = path[0, :2] * 1e3, path[-1, :2] * 1e3
    base = (
        f"jtraj_case: {samples} samples over {duration:g} s; handle path from "
        f"({p0[0]:.1f}, {p0[1]:.1f}) mm to ({p1[0]:.1f}, {p1[1]:.1f}) mm"
    )
    if problems:
        return _result(check, value, tol, "deg", False, f"{base}: " + "; ".join(problems))
    msg = f"{base}; max deviation {value:.3g} deg <= {tol:g} deg, boundary velocity/acceleration 0"
    return _result(check, value, tol, "deg", True, msg)


ORACLES: dict[str, Oracle] = {
    "ik_consistency": ik_consistency,
    "tracking": tracking,
    "fk": fk_check,
    "phase": phase,
    "period": period,
    "cycle_count": cycle_count,
    "range_of_motion": range_of_motion,
    "velocity_limit": velocity_limit,
    "bend_angle": bend_angle,
    "lost_steps": lost_steps,
    "reaction": reaction,
    "cycle_times": cycle_times,
    "e2e": e2e,
    "bus_load": bus_load,
    "final_state": final_state,
    "jtraj_case": jtraj_case,
}


def judge_check(record: RunRecord, check: Check) -> CheckResult:
    """One check; an oracle that raises gives a failed result naming the error."""
    oracle = ORACLES.get(check.kind)
    if oracle is None:
        return _fail(check, f"no oracle for check kind '{check.kind}'")
    try:
        return oracle(record, check)
    except Exception as exc:  # a broken oracle must not hide the other checks
        log.exception("oracle %s failed", check.name)
        return _fail(check, f"{check.kind}: the oracle failed: {type(exc).__name__}: {exc}")


def judge(record: RunRecord, scenario: Scenario) -> list[CheckResult]:
    """Every whole-run check of ``scenario``, in file order."""
    return [judge_check(record, c) for c in scenario.checks]


__all__ = ["ORACLES", "fault_windows", "fit_period", "full_speed_mask", "judge", "judge_check"]

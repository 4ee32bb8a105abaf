"""The crawl's timing: period and speed scaling, side phase, cycle counts, the start.

- ``period`` (REQ-MOT-002): the measured shoulder's period against 24 s / speed;
- ``phase`` (REQ-MOT-003): right behind left, 0 deg synchronous, 180 deg alternating;
- ``cycle_count`` (REQ-MOT-006): each session's completed cycles against its repetitions, and a
  new session counting from 0;
- ``crawl_start`` (REQ-MOT-004): how long after the accepted START (and its approach move) the
  crawl began, from the prediction's alignment (:mod:`bench.scenario.predict`);
- ``stop_ramp`` (REQ-MOT-005): from an HMI STOP to ready.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from bench.protocol import Command, Mode, State
from bench.report.results import CheckResult
from bench.requirements import nominal_si
from bench.scenario.model import Check
from bench.scenario.oracles import CheckKind, register
from bench.scenario.oracles.common import (
    DEG,
    POSITIVE,
    fail,
    limit,
    not_judged,
    obj,
    result,
    states_at_samples,
    wrap,
)
from bench.scenario.record import HMI_COMMAND, BoolArray, FloatArray, RunRecord

#: period / phase: harmonics fitted with the fundamental. 1: a pure sine. More harmonics make
#: the fit ill-conditioned over the less-than-one-period windows of a one-repetition session.
HARMONICS = 1


def _stretch_starts(mask: BoolArray) -> list[int]:
    return [int(i) for i in np.flatnonzero(mask & ~np.r_[False, mask[:-1]])]


def full_speed_mask(record: RunRecord) -> BoolArray:
    """Samples of the sessions at full speed: predicted (on both sides), at least
    ``limits.ramp_s`` after the start of the prediction (the start ramp; an approach move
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
    """The machine's shoulder angle at full speed: the closed-form IK of the measured handle
    pose with the entered chain (the firmware's own joint coordinates, as ``tracking`` uses).
    It is the patient's measured shoulder when the patient is that chain; a realistic patient's
    shoulder girdle would otherwise bend the waveform the period and phase are fitted to."""
    from bench.kinematics import ik

    m = full_speed_mask(record)
    for s in record.sides.values():
        m &= np.isfinite(s.handle_pose).all(axis=1)
    if m.sum() < 10 or record.t_s[m][-1] - record.t_s[m][0] < 1.0:
        return None
    return record.t_s[m], {n: ik(record.arm, s.handle_pose[m]).q[:, 0]
                           for n, s in record.sides.items()}  # fmt: skip


def _crawl_sessions(record: RunRecord) -> list[dict[str, Any]]:
    return [a for a in record.alignment if a.get("mode") in ("passive_sync", "passive_alternating")]


def period(record: RunRecord, check: Check) -> CheckResult:
    """Period (s) of the measured shoulder angle (left side, else the first) over the full-speed
    part, by a least-squares sinusoid fit between half and twice the expected period (24 s /
    the session's speed, or ``expected_s``); value is |measured - expected|."""
    expected = check.get("expected_s")
    if expected is None:
        speeds = {float(a["speed"]) for a in _crawl_sessions(record)}
        if len(speeds) != 1:
            return not_judged(
                check, f"period: {len(speeds)} crawl speeds in the run; give expected_s", "s"
            )
        expected = nominal_si("REQ-MOT-002") / speeds.pop()
    expected = float(expected)
    tol = limit(check, "tol_s", "REQ-MOT-002")
    win = _shoulder_window(record)
    if win is None:
        return not_judged(check, "period: no full-speed crawl (RUNNING for > ramp + 1 s)", "s")
    t, x = win
    side = "left" if "left" in x else next(iter(x))
    p = fit_period(t, x[side], 0.5 * expected, 2.0 * expected)
    err = abs(p - expected)
    passed = err <= tol
    msg = (
        f"period ({side} shoulder): {p:.4f} s, expected {expected:g} +/- {tol:g} s "
        f"(off by {err:.4f} s, over {t[-1] - t[0]:.1f} s at full speed)"
    )
    return result(check, err, tol, "s", passed, msg)


def phase(record: RunRecord, check: Check) -> CheckResult:
    """Phase (deg) of the right shoulder behind the left, from the fundamental's complex
    amplitude over the full-speed part: 0 in synchronous mode, 180 alternating (default from
    the session's mode); value is the wrapped |phase - expected|."""
    exp = check.get("expected_rad")
    if exp is None:
        modes = {a["mode"] for a in _crawl_sessions(record)}
        if len(modes) != 1:
            return not_judged(
                check, f"phase: {len(modes)} crawl modes in the run; give expected_deg", "deg"
            )
        exp = math.pi if modes.pop() == "passive_alternating" else 0.0
    expected = float(exp) * DEG
    tol = limit(check, "tol_rad", "REQ-MOT-003") * DEG
    win = _shoulder_window(record)
    if win is None or not {"left", "right"} <= set(win[1]):
        return not_judged(check, "phase: no full-speed crawl of both sides", "deg")
    t, x = win
    tt = t - t[0]
    span = float(tt[-1])
    p = fit_period(tt, x["left"], 1.0, max(4.0 * span, 2.0))
    omega = 2 * math.pi / p
    zl, _ = _sine_fit(tt, x["left"], omega)
    zr, _ = _sine_fit(tt, x["right"], omega)
    if abs(zl) < 1e-9 or abs(zr) < 1e-9:
        still = "left" if abs(zl) < 1e-9 else "right"
        return fail(check, f"phase: the {still} shoulder does not move", "deg")
    ph = math.degrees(math.atan2((zl * zr.conjugate()).imag, (zl * zr.conjugate()).real))
    err = abs(float(wrap(math.radians(ph - expected)))) * DEG
    passed = err <= tol
    got = (
        "in phase (synchronous)"
        if abs(ph) < 30
        else ("in anti-phase (alternating)" if abs(abs(ph) - 180) < 30 else f"{ph:.1f} deg apart")
    )
    want = {0.0: "synchronous", 180.0: "alternating"}.get(abs(expected) % 360, f"{expected:g} deg")
    msg = (
        f"phase: right shoulder {ph:.2f} deg behind the left ({got}), expected {expected:g} "
        f"+/- {tol:g} deg ({want}); amplitudes {abs(zl) * DEG:.1f} / {abs(zr) * DEG:.1f} deg, "
        f"period {p:.2f} s"
    )
    return result(check, err, tol, "deg", passed, msg)


def cycle_count(record: RunRecord, check: Check) -> list[CheckResult]:
    """Each crawl session's completed cycles (the largest CycleCount of the timeline while it
    ran) against ``expected`` (default: its repetitions, unless a STOP or a fault ended it); a
    session counts from 0 (its first running frame says 0)."""
    tl = record.timeline
    if not len(tl):
        return [not_judged(check, "cycle_count: no Controller_State frame received", "cycles")]
    sessions = [a for a in record.alignment if a.get("mode") != "active"]
    starts = [a["t_accepted_s"] for a in sessions]
    if not starts:  # no session predicted: the whole timeline against expected
        expected = check.get("expected")
        if expected is None:
            return [not_judged(check, "cycle_count: no crawl session in the run", "cycles")]
        got = int(tl.cycle_count.max())
        return [
            result(
                check,
                got,
                expected,
                "cycles",
                got == int(expected),
                f"cycle_count: controller reported {got} completed cycle(s), expected "
                f"{int(expected)}",
            )
        ]
    out = []
    for k, a in enumerate(sessions):
        t0, t1 = starts[k], starts[k + 1] if k + 1 < len(starts) else math.inf
        m = (tl.t_s >= t0) & (tl.t_s < t1)
        name = check.name if len(sessions) == 1 else f"{check.name}.session{k + 1}"
        if not m.any():
            out.append(
                result(
                    check,
                    None,
                    None,
                    "cycles",
                    False,
                    f"cycle_count: no Controller_State during session {k + 1}",
                    name=name,
                )
            )
            continue
        counts = tl.cycle_count[m]
        running = tl.state[m] == int(State.RUNNING)
        got = int(counts.max())
        expected = check.get("expected")
        natural = str(a.get("end", "")).startswith("to its natural end")
        if expected is None and natural and int(a.get("repetitions", 0)) > 0:
            expected = int(a["repetitions"])
        problems = []
        first = int(counts[running][0]) if running.any() else 0
        if first != 0:
            problems.append(f"the session's first running frame counts {first}, not 0")
        if expected is not None and got != int(expected):
            problems.append(f"{got} completed cycle(s), expected {int(expected)}")
        msg = f"cycle_count session {k + 1}: controller reported {got} completed cycle(s)"
        if expected is not None:
            msg += f", expected {int(expected)}"
        if problems:
            msg = f"cycle_count session {k + 1}: " + "; ".join(problems)
        out.append(
            result(
                check,
                got,
                None if expected is None else float(expected),
                "cycles",
                not problems,
                msg,
                t_s=float(tl.t_s[m][-1]),
                name=name,
            )
        )
    return out


def crawl_start(record: RunRecord, check: Check) -> list[CheckResult]:
    """Per crawl session (REQ-MOT-004): the arms reach the session's start pose within the
    approach the limits allow, and the crawl begins within the limit of their arrival (from the
    prediction's free fit, :mod:`bench.scenario.predict`)."""
    lim = limit(check, "max_s", "REQ-MOT-004") * 1e3
    sessions = _crawl_sessions(record)
    if not sessions:
        return [not_judged(check, "crawl_start: no accepted crawl session", "ms")]
    out = []
    for a in sessions:
        name = check.name if len(sessions) == 1 else f"{check.name}.session{a['session']}"
        t_acc, appr = float(a["t_accepted_s"]), float(a["approach_s"])
        allowed_s = appr + lim / 1e3
        label = f"crawl_start session {a['session']}"
        if a.get("at_start_s") is None:
            end = float(a.get("end_s", record.t_s[-1]))
            if end - t_acc > allowed_s:
                out.append(result(check, None, lim, "ms", False,
                                  f"{label}: the arms never reached the session's start pose in "
                                  f"the {end - t_acc:.2f} s it ran; the approach limits allow "
                                  f"{allowed_s:.2f} s", t_s=t_acc, name=name))  # fmt: skip
            else:
                out.append(not_judged(check, f"{label}: {a['end']}", "ms", name=name))
            continue
        took = float(a["at_start_s"]) - t_acc
        if took > allowed_s:
            out.append(result(check, None, lim, "ms", False,
                              f"{label}: the approach to the start pose took {took:.3f} s, more "
                              f"than the {allowed_s:.3f} s its limits allow", t_s=t_acc,
                              name=name))  # fmt: skip
            continue
        if a.get("start_s") is None:
            out.append(not_judged(check, f"{label}: {a['end']}", "ms", name=name))
            continue
        delay_ms = (float(a["start_s"]) - max(t_acc + appr, float(a["at_start_s"]))) * 1e3
        passed = delay_ms <= lim
        msg = (
            f"{label}: the crawl began {float(a['start_s']) - t_acc:.3f} s after the accepted "
            f"START at t={t_acc:.3f} s, {max(delay_ms, 0.0):.1f} ms after the {appr:.3f} s "
            f"approach its limits allow {'<=' if passed else '>'} limit {lim:g} ms"
        )
        out.append(result(check, max(delay_ms, 0.0), lim, "ms", passed, msg, t_s=t_acc, name=name))
    return out


def reported_phase(record: RunRecord, check: Check) -> CheckResult:
    """While each predicted crawl runs (before any stop), Controller_State.Phase against the
    fraction of the fundamental cycle the crawl's time has reached, and CycleCount against the
    cycles it completed (REQ-PROT-008)."""
    from bench.kinematics.session import CrawlPlan

    lim = limit(check, "max_cycles", "REQ-PROT-008")
    tl = record.timeline
    worst: tuple[float, float, float, float] | None = None  # err, t, reported, expected
    count_bad: tuple[float, int, int] | None = None
    judged = 0
    for a in _crawl_sessions(record):
        t0 = a.get("start_used_s")
        if t0 is None or record.trajectory is None:
            continue
        plan = CrawlPlan(record.arm, record.trajectory, speed_scale=float(a["speed"]),
                         repetitions=int(a["repetitions"]) or 10_000,
                         ramp_s=record.limits.ramp_s)  # fmt: skip
        end = min(float(a.get("end_s", math.inf)), float(a.get("stop_s", math.inf)))
        m = (tl.t_s >= t0) & (tl.t_s < min(end, t0 + plan.stop_time_s))
        m &= tl.state == int(State.RUNNING)
        if not m.any():
            continue
        t = tl.t_s[m]
        tau, _, _ = plan.wave_time(t - t0)
        cycles = tau / plan.period_s
        expected = np.mod(cycles, 1.0)
        got = tl.phase[m]
        err = np.abs(np.mod(got - expected + 0.5, 1.0) - 0.5)
        # a frame sent just as a cycle completes may count either side of it
        want_n = np.floor(cycles + 1e-9)
        off = np.abs(tl.cycle_count[m] - want_n) > 0
        near_edge = np.minimum(expected, 1.0 - expected) <= lim
        n_bad = np.flatnonzero(off & ~near_edge)
        judged += int(m.sum())
        i = int(np.argmax(err))
        if worst is None or err[i] > worst[0]:
            worst = (float(err[i]), float(t[i]), float(got[i]), float(expected[i]))
        if n_bad.size and count_bad is None:
            j = int(n_bad[0])
            count_bad = (float(t[j]), int(tl.cycle_count[m][j]), int(want_n[j]))
    if worst is None or not judged:
        return not_judged(check, "reported_phase: no crawl ran", "cycles")
    err, tw, got_p, exp_p = worst
    passed = err <= lim and count_bad is None
    msg = (
        f"reported_phase: worst Phase {got_p:.4f} at t={tw:.3f} s against the crawl's "
        f"{exp_p:.4f} (off by {err:.4f} cycles, limit {lim:g}) over {judged} frames"
    )
    if count_bad is not None:
        msg += (
            f"; CycleCount {count_bad[1]} at t={count_bad[0]:.3f} s, the crawl had completed "
            f"{count_bad[2]}"
        )
    return result(check, err, lim, "cycles", passed, msg, t_s=tw)


def stop_ramp(record: RunRecord, check: Check) -> list[CheckResult]:
    """From each HMI STOP sent while a session ran to the controller reporting ready."""
    lim = limit(check, "max_s", "REQ-MOT-005")
    tl = record.timeline
    stops = [
        e.t_s
        for e in record.events_of(HMI_COMMAND)
        if int(e.info.get("command", -1)) == int(Command.STOP)
    ]
    out = []
    for k, t in enumerate(stops):
        i = tl.index_at(t)
        if i < 0 or int(tl.state[i]) != int(State.RUNNING):
            continue
        name = check.name if len(stops) == 1 else f"{check.name}#{k + 1}"
        ready = np.flatnonzero((tl.t_s > t) & (tl.state == int(State.READY)))
        if not ready.size:
            out.append(
                result(
                    check,
                    None,
                    lim,
                    "s",
                    False,
                    f"stop_ramp: STOP at t={t:.3f} s, never ready afterwards "
                    f"(last state {State(int(tl.state[-1])).name.lower()})",
                    t_s=t,
                    name=name,
                )
            )
            continue
        took = float(tl.t_s[ready[0]]) - t
        passed = took <= lim
        out.append(
            result(
                check,
                took,
                lim,
                "s",
                passed,
                f"stop_ramp: ready {took:.3f} s after STOP at t={t:.3f} s "
                f"{'<=' if passed else '>'} limit {lim:g} s",
                t_s=t,
                name=name,
            )
        )
    if not out:
        return [not_judged(check, "stop_ramp: no STOP sent while a session ran", "s")]
    return out


def _has_start(modes: tuple[Mode, ...]) -> Any:
    def applies(s: Any) -> bool:
        from bench.scenario.steps.hmi import HmiStep

        return any(
            isinstance(st, HmiStep) and st.command is Command.START and st.mode in modes
            for st in s.steps
        )

    return applies


CRAWL = (Mode.PASSIVE_SYNC, Mode.PASSIVE_ALTERNATING)


def _stops_a_crawl(s: Any) -> bool:
    from bench.scenario.steps.hmi import HmiStep

    return _has_start(CRAWL)(s) and any(
        isinstance(st, HmiStep) and st.command is Command.STOP for st in s.steps
    )


_POS = POSITIVE

register(
    CheckKind.limited(
        "period",
        obj("REQ-MOT-002: the crawl period (default 24 s / speed)", expected_s=_POS, tol_s=_POS),
        period,
        "REQ-MOT-002",
        "tol_s",
        basis="entered",
    ),
    CheckKind.limited(
        "phase",
        obj(
            "REQ-MOT-003: right shoulder behind the left (default from the mode)",
            expected_deg={"type": "number"},
            tol_deg=_POS,
        ),
        phase,
        "REQ-MOT-003",
        "tol_rad",
        basis="entered",
    ),
    CheckKind(
        "cycle_count",
        obj(
            "REQ-MOT-006: completed crawl cycles per session (default: "
            "the repetitions of a session that ran to its end)",
            expected={"type": "integer", "minimum": 0},
        ),
        cycle_count,
        lambda p: ("REQ-MOT-006",),
    ),
    CheckKind.limited(
        "crawl_start",
        obj(
            "REQ-MOT-004: the crawl begins within the limit of the "
            "accepted START (and its approach move)",
            max_ms=_POS,
        ),
        crawl_start,
        "REQ-MOT-004",
        "max_s",
        implicit=True,
        applies=_has_start(CRAWL),
    ),
    CheckKind(
        "reported_phase",
        obj(
            "REQ-PROT-008: Controller_State's Phase and CycleCount while a crawl runs",
            max_cycles=_POS,
        ),
        reported_phase,
        lambda p: ("REQ-PROT-008",),
        implicit=True,
        applies=_has_start(CRAWL),
    ),
    CheckKind.limited(
        "stop_ramp",
        obj("REQ-MOT-005: from an HMI STOP to ready", max_s=_POS),
        stop_ramp,
        "REQ-MOT-005",
        "max_s",
        implicit=True,
        applies=_stops_a_crawl,
    ),
)

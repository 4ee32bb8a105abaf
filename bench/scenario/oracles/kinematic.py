"""Kinematic consistency and tracking: the measured arm against the kinematics.

- ``ik_consistency`` (REQ-KIN-001): IK of the measured handle pose vs the measured joints (the
  paper's Fig. 5 comparison);
- ``fk`` (REQ-KIN-002): FK of the measured joints vs the measured handle position;
- ``tracking`` (REQ-MOT-001): the measured joints vs the session's predicted motion
  (:mod:`bench.scenario.predict`), each side on its own;
- ``jtraj_case`` (REQ-KIN-003): the paper's jtraj case, pure kinematics.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from bench.kinematics import fk, ik, jtraj
from bench.report.results import CheckResult
from bench.scenario.model import Check
from bench.scenario.oracles import CheckKind, register
from bench.scenario.oracles.common import (
    DEG,
    limit,
    no_looser,
    not_judged,
    notes,
    result,
    sides_of,
    worst,
    wrap,
)
from bench.scenario.record import FloatArray, RunRecord

#: jtraj_case: boundary velocity (rad/s) and acceleration (rad/s^2) that count as zero
JTRAJ_BOUNDARY_TOL = 1e-9


def _per_side(
    record: RunRecord,
    check: Check,
    what: str,
    rid: str,
    errors: Callable[[str], tuple[FloatArray, str]],
    sym: tuple[str, str],
) -> list[CheckResult]:
    lim = limit(check, "max_rad", rid) * DEG
    out: list[CheckResult] = []
    for side in sides_of(check, record):
        err, note = errors(side)
        name = check.name if check.get("side", "both") != "both" else f"{check.name}.{side}"
        w = worst(err, record)
        if w is None:
            msg = f"{what}.{side}: no samples to compare" + notes([note])
            out.append(not_judged(check, msg, "deg", name=name))
            continue
        value, joint, t, _ = w
        v = value * DEG
        passed = v <= lim
        rel = "<=" if passed else ">"
        msg = (
            f"{what}.{side}: max |{sym[0]} - {sym[1]}| = {v:.4f} deg ({joint} at t={t:.3f} s) "
            f"{rel} limit {lim:g} deg" + notes([note])
        )
        out.append(result(check, v, lim, "deg", passed, msg, t_s=t, name=name))
    return out


def ik_consistency(record: RunRecord, check: Check) -> list[CheckResult]:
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
        err[ok] = np.abs(wrap(res.q - s.q_meas_rad[ok]))
        bad = ~res.ok & (res.code != 3)  # outside the joint range is still a valid answer
        note = ""
        if bad.any():
            first = int(np.flatnonzero(bad)[0])
            t0 = float(record.t_s[ok][first])
            note = f"IK found {int(bad.sum())} pose(s) {res.reason[first]} (first at t={t0:.3f} s)"
        return err, note

    return _per_side(record, check, "ik_consistency", "REQ-KIN-001", errors, ("q_ik", "q_meas"))


def tracking(record: RunRecord, check: Check) -> list[CheckResult]:
    """Max |q_machine - q_pred| (deg) where the session's motion is predicted, per side.

    ``q_machine`` is the closed-form IK of the measured handle pose with the arm chain the
    firmware was told (the entered patient): what the machine did, in the firmware's own joint
    coordinates. It equals the patient's measured joints when the patient is that chain; a
    patient who differs from it is judged by ``ik_consistency``, ``range_of_motion`` and the
    patient checks, not here. On the wall clock the bench's measured lateness
    (:func:`bench.scenario.oracles.bus.bench_jitter`) blurs when a sample was taken: an error
    within the prediction's own motion over that blur is not counted."""

    def errors(side: str) -> tuple[FloatArray, str]:
        s = record.sides[side]
        err = np.full(s.q_meas_rad.shape, np.nan)
        m = s.predicted & np.isfinite(s.handle_pose).all(axis=1)
        if m.any():
            q_machine = ik(record.arm, s.handle_pose[m]).q
            err[m] = np.abs(wrap(q_machine - s.q_pred_rad[m]))
            if blur_s > 0 and m.sum() > 1:  # on the wall clock: the time axis is this blurred
                rate = np.abs(np.gradient(s.q_pred_rad[m], record.t_s[m], axis=0))
                err[m] = np.maximum(err[m] - rate * blur_s, 0.0)
        return err, "" if m.any() else "no crawl session was predicted"

    from bench.scenario.oracles.bus import bench_jitter

    blur_s = bench_jitter(record)[0]  # 0 on the virtual clock

    return _per_side(record, check, "tracking", "REQ-MOT-001", errors, ("q_machine", "q_pred"))


def fk_check(record: RunRecord, check: Check) -> list[CheckResult]:
    """Max distance (mm) between fk(arm, q_meas)[:2] and the measured handle position."""
    lim = limit(check, "max_m", "REQ-KIN-002") * 1e3
    out: list[CheckResult] = []
    for side in sides_of(check, record):
        name = check.name if check.get("side", "both") != "both" else f"{check.name}.{side}"
        s = record.sides[side]
        ok = np.isfinite(s.handle_pose).all(axis=1) & np.isfinite(s.q_meas_rad).all(axis=1)
        if not ok.any():
            msg = f"fk.{side}: no samples with joints and a handle pose"
            out.append(not_judged(check, msg, "mm", name=name))
            continue
        p = fk(record.arm, s.q_meas_rad[ok])[:, :2]
        d = np.hypot(*(p - s.handle_pose[ok, :2]).T)
        i = int(np.argmax(d))
        d_mm, t = float(d[i]) * 1e3, float(record.t_s[ok][i])
        fx, fy = p[i] * 1e3
        mx, my = s.handle_pose[ok][i, :2] * 1e3
        passed = d_mm <= lim
        msg = (
            f"fk.{side}: max |fk(q_meas) - handle| = {d_mm:.3f} mm at t={t:.3f} s (fk "
            f"({fx:.1f}, {fy:.1f}) mm, measured ({mx:.1f}, {my:.1f}) mm) "
            f"{'<=' if passed else '>'} limit {lim:g} mm"
        )
        out.append(result(check, d_mm, lim, "mm", passed, msg, t_s=t, name=name))
    return out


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
    acceleration, and a finite handle path fk(arm, q[:, arm_joints]). Value: the largest
    joint-angle deviation (deg)."""
    qa = np.asarray(check.params["qa_rad"], dtype=np.float64)
    qb = np.asarray(check.params["qb_rad"], dtype=np.float64)
    duration = float(check.params["duration_s"])
    samples = int(check.params.get("samples") or round(duration / check.params["step_s"]) + 1)
    tol = limit(check, "tol_rad", "REQ-KIN-003") * DEG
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
        return result(check, value, tol, "deg", False, f"{base}: " + "; ".join(problems))
    msg = f"{base}; max deviation {value:.3g} deg <= {tol:g} deg, boundary velocity/acceleration 0"
    return result(check, value, tol, "deg", True, msg)


def _jtraj_parse(ctx: Any, body: dict[str, Any], params: dict[str, Any], kp: Any) -> None:
    n = len(body["qa_deg"])
    if len(body["qb_deg"]) != n:
        raise ctx.err(f"qb_deg has {len(body['qb_deg'])} joints, qa_deg has {n}", *kp, "qb_deg")
    steps = body["duration_s"] / body["step_s"]
    if abs(steps - round(steps)) > 1e-9 or round(steps) < 1:
        raise ctx.err(
            f"duration_s {body['duration_s']} is not a whole number of step_s {body['step_s']}",
            *kp,
            "step_s",
        )
    params["samples"] = round(steps) + 1
    default = {3: [0, 1, 2], 6: [3, 4, 5]}
    arm = body.get("arm_joints", default.get(n))
    if arm is None:
        raise ctx.err(
            f"arm_joints is needed for {n} joints (which are shoulder, elbow, wrist)", *kp
        )
    if len(set(arm)) != 3 or max(arm) >= n:
        raise ctx.err(f"arm_joints {arm}: three distinct indices below {n}", *kp, "arm_joints")
    params["arm_joints"] = tuple(arm)
    params["qa_rad"] = tuple(params["qa_rad"])
    params["qb_rad"] = tuple(params["qb_rad"])
    no_looser(ctx, body, params, "tol_rad", "REQ-KIN-003", kp)


def _sided(rid: str, key: str) -> Any:
    def parse(ctx: Any, body: dict[str, Any], params: dict[str, Any], kp: Any) -> None:
        params.setdefault("side", "both")
        no_looser(ctx, body, params, key, rid, kp)

    return parse


def _side_name(kind: str) -> Callable[[Any], str]:
    return lambda p: kind if p.get("side", "both") == "both" else f"{kind}.{p['side']}"


def _max_deg(what: str) -> dict[str, Any]:
    return {
        "type": "object",
        "additionalProperties": False,
        "description": what,
        "properties": {
            "max_deg": {
                "type": "number",
                "exclusiveMinimum": 0,
                "description": "tighter limit than the requirement's (deg)",
            },
            "side": {"$ref": "#/$defs/side"},
        },
    }


def _crawls(s: Any) -> bool:
    from bench.protocol import Command, Mode
    from bench.scenario.steps.hmi import HmiStep

    return any(
        isinstance(st, HmiStep)
        and st.command is Command.START
        and st.mode in (Mode.PASSIVE_SYNC, Mode.PASSIVE_ALTERNATING)
        for st in s.steps
    )


register(
    CheckKind(
        "ik_consistency",
        _max_deg(
            "REQ-KIN-001: IK of the measured handle pose against the measured joints, per side"
        ),
        ik_consistency,
        lambda p: ("REQ-KIN-001",),
        _sided("REQ-KIN-001", "max_rad"),
        _side_name("ik_consistency"),
        basis="entered",
    ),
    CheckKind(
        "tracking",
        _max_deg("REQ-MOT-001: measured joints against the predicted motion, per side"),
        tracking,
        lambda p: ("REQ-MOT-001",),
        _sided("REQ-MOT-001", "max_rad"),
        _side_name("tracking"),
        basis="entered",
        implicit=True,
        applies=_crawls,
    ),
    CheckKind(
        "fk",
        {
            "type": "object",
            "additionalProperties": False,
            "description": "REQ-KIN-002: FK of the measured joints against the handle, per side",
            "properties": {
                "max_mm": {"type": "number", "exclusiveMinimum": 0},
                "side": {"$ref": "#/$defs/side"},
            },
        },
        fk_check,
        lambda p: ("REQ-KIN-002",),
        _sided("REQ-KIN-002", "max_m"),
        _side_name("fk"),
        basis="entered",
    ),
    CheckKind(
        "jtraj_case",
        {
            "type": "object",
            "additionalProperties": False,
            "description": "REQ-KIN-003: the paper's jtraj(qa, qb, 0:step_s:duration_s) case",
            "required": ["qa_deg", "qb_deg", "duration_s", "step_s"],
            "properties": {
                "qa_deg": {"type": "array", "items": {"type": "number"}, "minItems": 3},
                "qb_deg": {"type": "array", "items": {"type": "number"}, "minItems": 3},
                "duration_s": {"type": "number", "exclusiveMinimum": 0},
                "step_s": {"type": "number", "exclusiveMinimum": 0},
                "arm_joints": {
                    "type": "array",
                    "items": {"type": "integer", "minimum": 0},
                    "minItems": 3,
                    "maxItems": 3,
                    "description": "which joints are shoulder, elbow, wrist",
                },
                "tol_deg": {"type": "number", "exclusiveMinimum": 0},
            },
        },
        jtraj_case,
        lambda p: ("REQ-KIN-003",),
        _jtraj_parse,
    ),
)

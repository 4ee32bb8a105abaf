"""Active training: the handles yield to the patient against the resistance (REQ-ACT-001).

The bench runs REQ-ACT-001's admittance model itself, on the forces the handle sensors measured:
the pull along the crawl path's tangent (less the forces at the session's start, and less the
dead band) accelerates a virtual mass against a damping that grows with the resistance level;
the crawl time it reaches is compared with the crawl time the measured handle has reached along
the same path. A firmware that ignores the resistance, the dead band or the pull's direction
moves the handle at another rate and fails.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from bench.kinematics import crawl, fk, jacobian
from bench.protocol import Command, Mode, State
from bench.report.results import CheckResult
from bench.requirements import requirement
from bench.scenario.model import Check
from bench.scenario.oracles import CheckKind, register
from bench.scenario.oracles.common import limit, no_looser, not_judged, result
from bench.scenario.record import HMI_COMMAND, RunRecord

#: crawl-time grid of the path (s of eq. 4 time)
GRID_S = 0.002
#: the measured crawl time is searched this far behind and ahead of the last one (s)
SEARCH_BACK_S, SEARCH_AHEAD_S = 0.05, 0.4


def _path(record: RunRecord, spec: Any, end_tau: float) -> tuple[Any, Any, Any]:
    """Crawl times, handle positions (px, py) in P, and d(machine x, z)/dtau along the path."""
    tau = np.arange(0.0, end_tau + GRID_S, GRID_S)
    q, dq, _ = crawl(record.arm, spec, tau, check_range=False)
    pose = fk(record.arm, q)
    vel = np.einsum("...ij,...j->...i", jacobian(record.arm, q), dq)
    der = np.stack([vel[:, 0], -vel[:, 1]], axis=-1)  # machine z points up, P's y down
    return tau, pose[:, :2], der


def _session(record: RunRecord) -> tuple[dict[str, Any], float, float] | None:
    """The active session's parameters, its accepted time and where it ended."""
    for ev in record.accepted_commands(int(Command.START)):
        if int(ev.info.get("mode", -1)) != int(Mode.ACTIVE):
            continue
        reply = record.answer(ev)
        assert reply is not None
        t_acc = reply.t_s
        later = [e.t_s for e in record.events_of(HMI_COMMAND) if e.t_s > t_acc]
        tl = record.timeline
        running = np.flatnonzero((tl.t_s >= t_acc) & (tl.state == int(State.RUNNING)))
        if running.size:  # the session ends when the controller stops running it
            left = np.flatnonzero((tl.t_s > tl.t_s[running[0]]) & (tl.state != int(State.RUNNING)))
            if left.size:
                later.append(float(tl.t_s[left[0]]))
        end = min(later) if later else float(record.t_s[-1])
        return dict(ev.info), t_acc, end
    return None


#: a force frame the bench's sensor sent is read by the firmware's next control cycle: at a
#: sample's time the model uses the last frame sent at least this long before it
FRAME_LAG_S = 1e-6


def _forces(record: RunRecord) -> tuple[dict[str, Any], str]:
    """Each side's handle force (N, machine X and Z) at the record's samples, and where it
    comes from: the force frames the bench's sensors sent, as the firmware read them (the last
    frame before each sample), or, for a record without them, the bench's own readings of the
    plant (which draw the sensors' noise apart from the frames')."""
    sides = [s for s in ("left", "right") if s in record.sides]
    frames = {s: record.force_frames.get(s) for s in sides}
    t = record.t_s
    if sides and all(f is not None and len(f) for f in frames.values()):
        out: dict[str, Any] = {}
        for s, f in frames.items():
            assert f is not None
            k = np.searchsorted(f[:, 0], t - FRAME_LAG_S, side="right") - 1
            vals = np.full((len(t), 2), np.nan)
            ok = k >= 0
            vals[ok] = f[k[ok], 1:3]
            out[s] = vals
        return out, "the force frames the firmware read"
    return {s: record.sides[s].handle_force_xz_N for s in sides}, "the bench's force readings"


def active(record: RunRecord, check: Check) -> CheckResult:
    """Worst |measured - modelled| crawl time over the active session (REQ-ACT-001)."""
    spec = record.trajectory
    if spec is None:
        return not_judged(check, "active: the record has no crawl trajectory", "s")
    got = _session(record)
    if got is None:
        return not_judged(check, "active: no accepted active-mode session", "s")
    info, t_acc, t_end = got
    p = requirement("REQ-ACT-001").parameters
    mass, c, band, vmax = p["mass_kg"], p["damping_Ns_per_level"], p["dead_band_N"], p["max_rate"]
    level = round(float(info.get("resistance", 0.0)) * 10.0)
    damping = c * (1.0 + level)
    period = max(spec.periods_s)
    end_tau = period * max(1, int(info.get("repetitions", 0)) or 1)
    tau_grid, path, der = _path(record, spec, end_tau)
    t = record.t_s
    m = (t > t_acc + 0.005) & (t <= t_end)
    idx = np.flatnonzero(m)
    if len(idx) < 10:
        return not_judged(check, "active: the session was too short to judge", "s")
    fs, source = _forces(record)
    if not fs or not all(np.isfinite(f[idx[0]]).all() for f in fs.values()):
        return not_judged(check, "active: the record has no handle forces", "s")
    tare = {s: f[idx[0]].copy() for s, f in fs.items()}
    hp = record.sides["left"].handle_pose[:, :2]
    tau_m = rate = 0.0
    meas = 0.0
    worst = (0.0, float(t[idx[0]]), 0.0, 0.0)
    dt = record.dt_s
    for i in idx:
        g = int(min(max(round(tau_m / GRID_S), 0), len(tau_grid) - 1))
        d = der[g]
        norm = math.hypot(d[0], d[1])
        pull = 0.0
        if norm > 1e-9:
            for s, f in fs.items():
                fx, fz = f[i] - tare[s]
                if math.isfinite(fx) and math.isfinite(fz):
                    pull += (fx * d[0] + fz * d[1]) / norm
        pull = math.copysign(max(abs(pull) - band, 0.0), pull)
        rate = min(max(rate + (pull - damping * rate) / mass * dt, 0.0), vmax)
        tau_m = min(tau_m + rate * dt, end_tau)
        lo = max(0, int((meas - SEARCH_BACK_S) / GRID_S))
        hi = min(len(tau_grid), int((meas + SEARCH_AHEAD_S) / GRID_S) + 1)
        if np.isfinite(hp[i]).all() and hi > lo:
            k = lo + int(np.argmin(np.hypot(*(path[lo:hi] - hp[i]).T)))
            meas = float(tau_grid[k])
        err = abs(meas - tau_m)
        if err > worst[0]:
            worst = (err, float(t[i]), meas, tau_m)
    tol = limit(check, "max_s", "REQ-ACT-001")
    err, tw, tm, tmod = worst
    passed = err <= tol
    msg = (
        f"active: at resistance level {level} the handles reached crawl time {tm:.3f} s at "
        f"t={tw:.3f} s where the admittance model (mass {mass:g} kg, damping {damping:g} N s, "
        f"dead band {band:g} N) reaches {tmod:.3f} s: off by {err:.3f} s "
        f"{'<=' if passed else '>'} limit {tol:g} s; at the end {meas:.3f} s vs {tau_m:.3f} s "
        f"(forces: {source})"
    )
    return result(check, err, tol, "s", passed, msg, t_s=tw)


def _parse(ctx: Any, body: dict[str, Any], params: dict[str, Any], kp: Any) -> None:
    no_looser(ctx, body, params, "max_s", "REQ-ACT-001", kp)


def _actives(s: Any) -> bool:
    from bench.scenario.steps.hmi import HmiStep

    return any(isinstance(st, HmiStep) and st.mode is Mode.ACTIVE for st in s.steps)


register(
    CheckKind(
        "active",
        {
            "type": "object",
            "additionalProperties": False,
            "description": "REQ-ACT-001: the handles follow the admittance model at the resistance",
            "properties": {"max_s": {"type": "number", "exclusiveMinimum": 0}},
        },
        active,
        lambda p: ("REQ-ACT-001", "REQ-ACT-002"),
        _parse,
        implicit=True,
        applies=_actives,
    ),
)

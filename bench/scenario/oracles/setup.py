"""Setup tolerances: when the controller first reports ready after a SETUP (REQ-SET-001/002).

The setup axes must be within the limit of their targets (what the console last sent, else the
device defaults) and both handles at the crawl's start pose (eq. 4 at t = 0, FK of the arm the
firmware was told), both measured from the simulation's truth at that moment.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from bench.kinematics import crawl, fk
from bench.protocol import Command, State
from bench.report.results import CheckResult
from bench.scenario.model import Check
from bench.scenario.oracles import CheckKind, register
from bench.scenario.oracles.common import limit, no_looser, not_judged, result
from bench.scenario.record import SETUP_AXES, SETUP_TARGETS, RunRecord


def setup(record: RunRecord, check: Check) -> list[CheckResult]:
    """At the first ready after each SETUP: axes at their targets, handles at the start pose."""
    cmds = [e.t_s for e in record.accepted_commands(int(Command.SETUP))]
    if not cmds or record.setup is None:
        return [not_judged(check, "setup: no SETUP command in the run", "mm")]
    tl = record.timeline
    tol_axis = limit(check, "max_m", "REQ-SET-001") * 1e3
    tol_pose = limit(check, "pose_max_m", "REQ-SET-002") * 1e3
    out: list[CheckResult] = []
    for k, t_cmd in enumerate(cmds):
        sfx = "" if len(cmds) == 1 else f"#{k + 1}"
        ready = np.flatnonzero((tl.t_s > t_cmd) & (tl.state == int(State.READY)))
        nxt = [c for c in cmds if c > t_cmd]
        if not ready.size or (nxt and tl.t_s[ready[0]] > nxt[0]):
            continue  # the setup never completed: the scenario's wait says so
        t_ready = float(tl.t_s[ready[0]])
        i = min(int(np.searchsorted(record.t_s, t_ready)), len(record.t_s) - 1)
        targets: dict[str, float] = {}
        for ev in record.events_of(SETUP_TARGETS):
            if ev.t_s <= t_cmd:
                targets.update({a: float(ev.info[a]) for a in SETUP_AXES if a in ev.info})
        pos = record.setup.position_m[i]
        errs = {a: abs(pos[j] - targets[a]) * 1e3 for j, a in enumerate(SETUP_AXES) if a in targets}
        if errs:
            axis, err = max(errs.items(), key=lambda kv: kv[1])
            passed = err <= tol_axis
            out.append(
                result(
                    check,
                    err,
                    tol_axis,
                    "mm",
                    passed,
                    f"setup{sfx}.axes: at ready (t={t_ready:.3f} s) {axis} is "
                    f"{err:.3f} mm from its target {targets[axis]:.4f} m "
                    f"{'<=' if passed else '>'} {tol_axis:g} mm",
                    t_s=t_ready,
                    name=f"{check.name}{sfx}.axes",
                    requirements=("REQ-SET-001",),
                )
            )
        if record.trajectory is not None:
            worst = (0.0, "")
            for side in ("left", "right"):
                s = record.sides.get(side)
                if s is None or not np.isfinite(s.handle_pose[i, :2]).all():
                    continue
                q0, _, _ = crawl(
                    record.arm,
                    record.trajectory,
                    np.array([0.0]),
                    phase_offset_rad=0.0,
                    check_range=False,
                )
                p0 = fk(record.arm, q0[0])[:2]
                d = float(np.hypot(*(p0 - s.handle_pose[i, :2]))) * 1e3
                if d >= worst[0]:
                    worst = (d, side)
            if worst[1]:
                passed = worst[0] <= tol_pose
                out.append(
                    result(
                        check,
                        worst[0],
                        tol_pose,
                        "mm",
                        passed,
                        f"setup{sfx}.start_pose: at ready (t={t_ready:.3f} s) the "
                        f"{worst[1]} handle is {worst[0]:.3f} mm from the crawl's start "
                        f"pose {'<=' if passed else '>'} {tol_pose:g} mm",
                        t_s=t_ready,
                        name=f"{check.name}{sfx}.start_pose",
                        requirements=("REQ-SET-002",),
                    )
                )
    return out or [not_judged(check, "setup: no SETUP reached ready", "mm")]


def _parse(ctx: Any, body: dict[str, Any], params: dict[str, Any], kp: Any) -> None:
    no_looser(ctx, body, params, "max_m", "REQ-SET-001", kp)
    no_looser(ctx, body, params, "pose_max_m", "REQ-SET-002", kp)


def _sets_up(s: Any) -> bool:
    from bench.scenario.steps.hmi import HmiStep

    return any(isinstance(st, HmiStep) and st.command is Command.SETUP for st in s.steps)


register(
    CheckKind(
        "setup",
        {
            "type": "object",
            "additionalProperties": False,
            "description": "REQ-SET-001/002: setup axes at their targets and handles at the start "
            "pose when ready",
            "properties": {
                "max_mm": {"type": "number", "exclusiveMinimum": 0},
                "pose_max_mm": {"type": "number", "exclusiveMinimum": 0},
            },
        },
        setup,
        lambda p: ("REQ-SET-001", "REQ-SET-002"),
        _parse,
        implicit=True,
        applies=_sets_up,
    ),
)

"""The true patient: joints against their anatomical range (REQ-PAT-001, REQ-PAT-002).

These judge the patient in the plant, not the chain the firmware is told: the record's
``range_excursion_rad`` and ``passive_moment_Nm`` come from the simulator's truth per joint and
side (:class:`bench.plant.truth.ArmTruth`), about the patient file's anatomical range
(``joint_limits_deg``, the record's ``anatomical_range_rad``), which is not the prescribed ROM.
A therapist's entry error can take the true joints where the firmware's own chain says they
are not; these checks see it.

- ``overstretch`` (REQ-PAT-001): degrees beyond the anatomical range, per joint and side;
- ``passive_moment`` (REQ-PAT-002): peak |passive elastic moment| in N m, per joint and side.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace
from typing import Any

import numpy as np

from bench.report.results import CheckResult
from bench.scenario.model import Check
from bench.scenario.oracles import CheckKind, register
from bench.scenario.oracles.common import (
    DEG,
    JOINTS,
    POSITIVE,
    limit,
    not_judged,
    obj,
    result,
    sides_of,
)
from bench.scenario.record import FloatArray, RunRecord


def _joints(check: Check) -> tuple[str, ...]:
    j = check.get("joint", "all")
    return JOINTS if j == "all" else (str(j),)


def _range_text(record: RunRecord, j: int) -> str:
    lo, hi = record.anatomical_range_rad[j] * DEG
    return f"[{lo:g}, {hi:g}] deg" if np.isfinite([lo, hi]).all() else "(range unknown)"


def _per_joint(
    record: RunRecord,
    check: Check,
    what: str,
    values: Callable[[str], FloatArray],
    lim: float,
    unit: str,
    describe: Callable[[str, int, float, float, int], str],
    rid: str,
) -> list[CheckResult]:
    """The peak of ``values(side)[:, j]`` (report units) per side and joint against ``lim``."""
    out: list[CheckResult] = []
    for side in sides_of(check, record):
        v = values(side)
        for joint in _joints(check):
            j = JOINTS.index(joint)
            name = f"{check.name}.{side}.{joint}"
            col = v[:, j] if v.ndim == 2 and v.shape[0] == len(record.t_s) else np.zeros(0)
            if not col.size or not np.isfinite(col).any():
                msg = (f"{what}.{side}.{joint}: the record has no true patient data "
                       "(a plant without the patient's ground truth)")  # fmt: skip
                out.append(replace(not_judged(check, msg, unit, name=name), requirements=(rid,)))
                continue
            i = int(np.nanargmax(col))
            peak, t = float(col[i]), float(record.t_s[i])
            over = int(np.count_nonzero(col > lim))
            passed = peak <= lim
            msg = describe(side, j, peak, t, over)
            out.append(result(check, peak, lim, unit, passed, msg, t_s=t, name=name,
                              requirements=(rid,)))  # fmt: skip
    return out


def overstretch(record: RunRecord, check: Check) -> list[CheckResult]:
    """Worst angle (deg) of each true patient joint beyond its anatomical range (REQ-PAT-001)."""
    lim = limit(check, "max_rad", "REQ-PAT-001") * DEG

    def values(side: str) -> FloatArray:
        return np.abs(record.sides[side].range_excursion_rad) * DEG

    def describe(side: str, j: int, peak: float, t: float, over: int) -> str:
        s = record.sides[side]
        q = float(s.q_meas_rad[record.t_s.searchsorted(t), j]) * DEG
        exc = float(s.range_excursion_rad[record.t_s.searchsorted(t), j])
        end = "below its lower end" if exc < 0 else "above its upper end"
        rel = "<=" if peak <= lim else ">"
        where = f"{peak:.2f} deg {end}" if peak > 0 else f"inside it ({_closest(record, s, j)})"
        return (
            f"overstretch.{side}.{JOINTS[j]}: the true patient's {JOINTS[j]} (anatomical range "
            f"{_range_text(record, j)}) worst {where}"
            + (f" (at {q:.1f} deg, t={t:.3f} s)" if peak > 0 else "")
            + f" {rel} limit {lim:g} deg"
            + (f"; {over} sample(s) over" if over else "")
            + _entered_note(record)
        )

    return _per_joint(record, check, "overstretch", values, lim, "deg", describe, "REQ-PAT-001")


def passive_moment(record: RunRecord, check: Check) -> list[CheckResult]:
    """Peak |passive elastic moment| (N m) of each true patient joint (REQ-PAT-002)."""
    lim = limit(check, "max_Nm", "REQ-PAT-002")

    def values(side: str) -> FloatArray:
        return np.abs(record.sides[side].passive_moment_Nm)

    def describe(side: str, j: int, peak: float, t: float, over: int) -> str:
        s = record.sides[side]
        k = record.t_s.searchsorted(t)
        q = float(s.q_meas_rad[k, j]) * DEG
        rel = "<=" if peak <= lim else ">"
        return (
            f"passive_moment.{side}.{JOINTS[j]}: the true patient's {JOINTS[j]} tissues bore "
            f"at most {peak:.3f} N m (at {q:.1f} deg, t={t:.3f} s; anatomical range "
            f"{_range_text(record, j)}) {rel} limit {lim:g} N m"
            + (f"; {over} sample(s) over" if over else "")
            + _entered_note(record)
        )

    return _per_joint(record, check, "passive_moment", values, lim, "N m", describe, "REQ-PAT-002")


def _closest(record: RunRecord, s: Any, j: int) -> str:
    """How close the joint came to either end of its anatomical range (deg)."""
    lo, hi = record.anatomical_range_rad[j]
    q = s.q_meas_rad[:, j]
    if not (np.isfinite([lo, hi]).all() and np.isfinite(q).any()):
        return "closest approach unknown"
    to_lo, to_hi = float(np.nanmin(q) - lo) * DEG, float(hi - np.nanmax(q)) * DEG
    end = "lower" if to_lo <= to_hi else "upper"
    return f"at closest {min(to_lo, to_hi):.1f} deg from its {end} end"


def _entered_note(record: RunRecord) -> str:
    """What the therapist entered, when it is not the true patient (m -> mm)."""
    t, e = record.true_arm, record.arm
    if t is None:
        return ""
    parts = [
        f"{name} {1e3 * (getattr(e, k) - getattr(t, k)):+.0f} mm"
        for name, k in (("l1", "l1"), ("upper arm", "l2"), ("forearm", "l3"), ("l4", "l4"))
        if abs(getattr(e, k) - getattr(t, k)) > 5e-4
    ]
    return f"; entered {', '.join(parts)} against the true patient" if parts else ""


_JOINT = {"enum": ["all", *JOINTS], "description": "one joint (default all)"}
_SIDE = {"$ref": "#/$defs/side"}

register(
    CheckKind.limited(
        "overstretch",
        obj(
            "REQ-PAT-001: the true patient's joints past their anatomical range, per joint and "
            "side (deg)",
            max_deg=POSITIVE,
            side=_SIDE,
            joint=_JOINT,
        ),
        overstretch,
        "REQ-PAT-001",
        "max_rad",
        basis="true",
    ),
    CheckKind.limited(
        "passive_moment",
        obj(
            "REQ-PAT-002: the peak passive elastic moment of the true patient's joints, per "
            "joint and side (N m)",
            max_Nm=POSITIVE,
            side=_SIDE,
            joint=_JOINT,
        ),
        passive_moment,
        "REQ-PAT-002",
        "max_Nm",
        basis="true",
    ),
)

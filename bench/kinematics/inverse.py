"""Closed-form inverse kinematics of the planar arm (DEVICE.md A.2, corrected eqs. 5-12).

Failure is a returned result, not an exception: :class:`IKResult` holds the joint angles, an
``ok`` flag and a reason per pose. Unreachable poses get the nearest stretched (or folded)
configuration, so ``q`` is finite wherever the pose is finite; a non-finite pose gives NaN.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from bench.device.model import ArmModel
from bench.kinematics._arrays import FloatArray, trailing

OK, UNREACHABLE, SINGULAR, OUTSIDE_RANGE, NON_FINITE = 0, 1, 2, 3, 4
REASONS = ("", "unreachable", "singular", "outside joint range", "non-finite input")
_REASONS = np.array(REASONS)

RANGE_TOL_RAD = 1e-9
"""Slack on the joint ranges, so a pose computed from a range limit is still inside."""
SINGULAR_SIN_TOL = 1e-6
"""|sin q2| below this is a straight (or fully folded) elbow. Rounding alone leaves about
sqrt(eps) ~ 1.5e-8 in sin q2 at the workspace boundary, so the threshold sits well above that."""

_TWO_PI = 2.0 * math.pi


@dataclass(frozen=True, eq=False)
class IKResult:
    """Joint angles ``q`` (..., 3), ``ok`` (...) and the failure ``code`` (...) per pose.

    When ``ok`` is False, ``q`` is still the best configuration found (see :func:`ik`).
    """

    q: FloatArray
    ok: NDArray[np.bool_]
    code: NDArray[np.int8]

    @property
    def reason(self) -> NDArray[np.str_]:
        """Reason strings per pose: "" when ok, else one of :data:`REASONS`."""
        return _REASONS[self.code]


def ik(arm: ArmModel, pose: ArrayLike, branch: ArrayLike = 1) -> IKResult:
    """Joint angles for handle poses ``[px, py, phi]`` (..., 3) on elbow ``branch``.

    ``branch`` +1 gives q2 >= 0, -1 gives q2 <= 0; an array broadcasts against the poses.
    q1 and q3 are returned in the 2 pi window centred on their joint range. Codes, by priority:
    non-finite input, unreachable (q is the nearest stretched/folded arm, cos q2 clipped to
    [-1, 1]), singular (|sin q2| < SINGULAR_SIN_TOL or the wrist on the shoulder), outside the
    arm's joint ranges (q as computed).
    """
    p = trailing("pose", pose, 3)
    b = _branch(branch)
    l1, l2, l3, l4 = arm.lengths
    c1 = 0.5 * (arm.ranges.shoulder.min + arm.ranges.shoulder.max)
    c3 = 0.5 * (arm.ranges.wrist.min + arm.ranges.wrist.max)
    px, py, phi = p[..., 0], p[..., 1], p[..., 2]
    with np.errstate(invalid="ignore", over="ignore"):
        a = px - l1 - l4 * np.cos(phi)
        bb = py - l4 * np.sin(phi)
        r2 = a * a + bb * bb
        h = (r2 - (l2 * l2 + l3 * l3)) * (0.5 / (l2 * l3))
        reach = np.abs(h) <= 1.0
        hc = np.clip(h, -1.0, 1.0)
        s2 = np.sqrt((1.0 - hc) * (1.0 + hc))
        q2 = np.arctan2(s2, hc)
        if b is not None:
            s2 = s2 * b
            q2 = q2 * b
        k1 = l2 + l3 * hc
        k2 = l3 * s2
        q1 = np.arctan2(bb * k1 - a * k2, a * k1 + bb * k2)
        q1 += _TWO_PI * np.rint((c1 - q1) * (1.0 / _TWO_PI))
        q3 = phi - q1 - q2
        q3 += _TWO_PI * np.rint((c3 - q3) * (1.0 / _TWO_PI))
        q = np.stack((q1, q2, q3), axis=-1)
        inside = ((q >= arm.q_min - RANGE_TOL_RAD) & (q <= arm.q_max + RANGE_TOL_RAD)).all(axis=-1)
        singular = (np.abs(s2) < SINGULAR_SIN_TOL) | (r2 == 0.0)
    code = np.where(inside, OK, OUTSIDE_RANGE).astype(np.int8)
    code[singular] = SINGULAR
    code[~reach] = UNREACHABLE
    if not reach.all():
        nonfinite = ~np.isfinite(p).all(axis=-1)
        if nonfinite.any():
            code[np.broadcast_to(nonfinite, code.shape)] = NON_FINITE
    return IKResult(q=q, ok=code == OK, code=code)


def _branch(branch: ArrayLike) -> FloatArray | None:
    """None for the +1 branch everywhere (no work), else a float array of +-1."""
    if type(branch) is int and branch == 1:
        return None
    b = np.asarray(branch, dtype=np.float64)
    if not np.all(np.abs(b) == 1.0):
        raise ValueError(f"branch must be +1 or -1 (elbow up/down), got {branch!r}")
    if b.ndim == 0 and b > 0:
        return None
    return b

"""Single-pose fast paths: :func:`crawl`, :func:`fk`, :func:`jacobian` and :func:`ik` for one
time or one pose, in plain Python floats (``math``), for the controller's 5 ms cycle.

The vectorised numpy functions are the reference: these evaluate the same formulas in the same
order, so they agree to floating-point rounding (``tests/kinematics/test_kin_single.py``), but
cost microseconds instead of the tens a numpy call on 1-element arrays costs. Vectors are tuples
``(x, y, z)``; the IK failure codes and reasons are :mod:`bench.kinematics.inverse`'s.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import NamedTuple

import numpy as np

from bench.device.model import ArmModel, CrawlSpec
from bench.kinematics.inverse import (
    NON_FINITE,
    OK,
    OUTSIDE_RANGE,
    RANGE_TOL_RAD,
    REASONS,
    SINGULAR,
    SINGULAR_SIN_TOL,
    UNREACHABLE,
)

Vec3 = tuple[float, float, float]
Mat3 = tuple[Vec3, Vec3, Vec3]
Trig = Callable[[float], float]

_TWO_PI = 2.0 * math.pi
_INV_TWO_PI = 1.0 / _TWO_PI
# wave name -> (sign, is_cos): sin gives (s, c, -s), cos gives (c, -s, -c)
_WAVES = {"sin": (1.0, False), "-sin": (-1.0, False), "cos": (1.0, True), "-cos": (-1.0, True)}


def _nan_sin(x: float) -> float:
    """``math.sin`` that gives NaN for an infinite argument, as numpy does (math raises)."""
    return math.nan if math.isinf(x) else math.sin(x)


def _nan_cos(x: float) -> float:
    return math.nan if math.isinf(x) else math.cos(x)


def crawl_one(
    arm: ArmModel,
    spec: CrawlSpec,
    t: float,
    speed_scale: float = 1.0,
    amplitude_scale: float | None = None,
    phase_offset_rad: float = 0.0,
) -> tuple[Vec3, Vec3, Vec3]:
    """Joint angles, velocities and accelerations of the crawl at one time ``t`` (s).

    As :func:`bench.kinematics.crawl` with ``check_range=False`` (``arm`` is unused, kept for
    the same signature): the caller checked the trajectory's range when it made its plan.
    """
    scale = spec.default_amplitude_scale if amplitude_scale is None else float(amplitude_scale)
    if not math.isfinite(scale):
        raise ValueError(f"amplitude_scale must be finite, got {amplitude_scale}")
    speed = float(speed_scale)
    if not (math.isfinite(speed) and speed > 0.0):
        raise ValueError(f"speed_scale must be finite and > 0, got {speed_scale!r}")
    t = float(t)
    phase = float(phase_offset_rad)
    periods = spec.periods_s
    fundamental = max(periods)
    q: list[float] = []
    qd: list[float] = []
    qdd: list[float] = []
    for name, period, amp0, off in zip(
        spec.waves, periods, spec.amplitudes_rad, spec.offsets_rad, strict=True
    ):
        try:
            sign, is_cos = _WAVES[name]
        except KeyError:
            known = ", ".join(_WAVES)
            raise ValueError(f"unknown crawl wave '{name}' (known: {known})") from None
        omega = 2.0 * math.pi * speed / period
        x = omega * t + phase * (fundamental / period)
        try:
            s, c = math.sin(x), math.cos(x)
        except ValueError:  # an infinite time: NaN, as numpy gives
            s = c = math.nan
        w, wd, wdd = (c, -s, -c) if is_cos else (s, c, -s)
        amp = sign * scale * amp0
        q.append(off + amp * w)
        qd.append(amp * omega * wd)
        qdd.append(amp * omega**2 * wdd)
    return (q[0], q[1], q[2]), (qd[0], qd[1], qd[2]), (qdd[0], qdd[1], qdd[2])


def fk_one(arm: ArmModel, q: Vec3) -> Vec3:
    """Handle pose ``(px, py, phi)`` for one joint configuration ``q``: :func:`fk` for one q."""
    try:
        return _fk(arm, q)
    except ValueError:  # an infinite angle
        return _fk(arm, q, _nan_sin, _nan_cos)


def _fk(arm: ArmModel, q: Vec3, sin: Trig = math.sin, cos: Trig = math.cos) -> Vec3:
    q1, q2, q3 = float(q[0]), float(q[1]), float(q[2])
    a12 = q1 + q2
    phi = a12 + q3
    px = arm.l1 + arm.l2 * cos(q1) + arm.l3 * cos(a12) + arm.l4 * cos(phi)
    py = arm.l2 * sin(q1) + arm.l3 * sin(a12) + arm.l4 * sin(phi)
    return (px, py, phi)


def _partials(arm: ArmModel, q: Vec3) -> tuple[float, float, float, float, float, float]:
    """Tip-ward partial sums (s1, s2, s3, c1, c2, c3): joint j moves every link from j on."""
    try:
        return _partial_sums(arm, q)
    except ValueError:  # an infinite angle
        return _partial_sums(arm, q, _nan_sin, _nan_cos)


def _partial_sums(
    arm: ArmModel, q: Vec3, sin: Trig = math.sin, cos: Trig = math.cos
) -> tuple[float, float, float, float, float, float]:
    q1 = float(q[0])
    a12 = q1 + q[1]
    a123 = a12 + q[2]
    s3, c3 = arm.l4 * sin(a123), arm.l4 * cos(a123)
    s2, c2 = arm.l3 * sin(a12) + s3, arm.l3 * cos(a12) + c3
    s1, c1 = arm.l2 * sin(q1) + s2, arm.l2 * cos(q1) + c2
    return s1, s2, s3, c1, c2, c3


def jacobian_one(arm: ArmModel, q: Vec3) -> Mat3:
    """d(px, py, phi)/dq at one ``q`` as rows (pose component) of columns (joint)."""
    s1, s2, s3, c1, c2, c3 = _partials(arm, q)
    return ((-s1, -s2, -s3), (c1, c2, c3), (1.0, 1.0, 1.0))


def handle_velocity_one(arm: ArmModel, q: Vec3, qd: Vec3) -> Vec3:
    """Handle velocity ``J(q) qd`` at one configuration."""
    s1, s2, s3, c1, c2, c3 = _partials(arm, q)
    a, b, c = qd
    return (-s1 * a - s2 * b - s3 * c, c1 * a + c2 * b + c3 * c, a + b + c)


def joint_velocity_one(arm: ArmModel, q: Vec3, v: Vec3) -> Vec3:
    """Joint velocities ``qd`` with ``J(q) qd = v``, in closed form (``np.linalg.solve(J, v)``).

    With the wrist's share removed, ``v`` is a 2x2 system in the shoulder and shoulder+elbow
    rates whose determinant is ``det J = l2 l3 sin q2``. Raises ``numpy.linalg.LinAlgError`` at
    an exact singularity, as ``np.linalg.solve`` does.
    """
    try:
        return _joint_velocity(arm, q, v)
    except ValueError:  # an infinite angle
        return _joint_velocity(arm, q, v, _nan_sin, _nan_cos)


def _joint_velocity(
    arm: ArmModel, q: Vec3, v: Vec3, sin: Trig = math.sin, cos: Trig = math.cos
) -> Vec3:
    q1 = float(q[0])
    a12 = q1 + q[1]
    a123 = a12 + q[2]
    s3, c3 = arm.l4 * sin(a123), arm.l4 * cos(a123)
    sa, ca = arm.l3 * sin(a12), arm.l3 * cos(a12)
    s1, c1 = arm.l2 * sin(q1), arm.l2 * cos(q1)
    w = float(v[2])  # the sum of all three joint rates
    ux = v[0] + s3 * w  # the elbow-to-shoulder part: -s1 r1 - sa r12 = ux, c1 r1 + ca r12 = uy
    uy = v[1] - c3 * w
    det = sa * c1 - s1 * ca  # = l2 l3 sin q2
    if det == 0.0:
        raise np.linalg.LinAlgError("Singular matrix")
    r1 = (ca * ux + sa * uy) / det
    r12 = -(c1 * ux + s1 * uy) / det
    return (r1, r12 - r1, w - r12)


class IKOne(NamedTuple):
    """One pose's IK: joint angles ``q`` (the best found when not ok) and the failure ``code``."""

    q: Vec3
    code: int

    @property
    def ok(self) -> bool:
        return self.code == OK

    @property
    def reason(self) -> str:
        """ "" when ok, else one of :data:`bench.kinematics.REASONS`."""
        return REASONS[self.code]


def _rint(x: float) -> float:
    """``np.rint``: half to even, the sign of a zero kept, NaN and inf passed through."""
    if not math.isfinite(x):
        return x
    return math.copysign(float(round(x)), x)


def ik_one(arm: ArmModel, pose: Vec3, branch: int = 1) -> IKOne:
    """Joint angles for one handle pose ``(px, py, phi)`` on elbow ``branch`` (+1 or -1).

    :func:`bench.kinematics.ik` for one pose: the same q window, codes and priorities.
    """
    if branch != 1 and branch != -1:
        raise ValueError(f"branch must be +1 or -1 (elbow up/down), got {branch!r}")
    l1, l2, l3, l4 = arm.l1, arm.l2, arm.l3, arm.l4
    rs, re, rw = arm.ranges.shoulder, arm.ranges.elbow, arm.ranges.wrist
    c1 = 0.5 * (rs.min + rs.max)
    c3 = 0.5 * (rw.min + rw.max)
    px, py, phi = float(pose[0]), float(pose[1]), float(pose[2])
    if math.isinf(phi):  # math.cos(inf) raises; numpy gives NaN
        cphi = sphi = math.nan
    else:
        cphi, sphi = math.cos(phi), math.sin(phi)
    a = px - l1 - l4 * cphi
    bb = py - l4 * sphi
    r2 = a * a + bb * bb
    h = (r2 - (l2 * l2 + l3 * l3)) * (0.5 / (l2 * l3))
    reach = abs(h) <= 1.0
    hc = min(max(h, -1.0), 1.0)  # NaN stays NaN, as in np.clip
    s2 = math.sqrt((1.0 - hc) * (1.0 + hc))
    q2 = math.atan2(s2, hc)
    if branch == -1:
        s2 = -s2
        q2 = -q2
    k1 = l2 + l3 * hc
    k2 = l3 * s2
    q1 = math.atan2(bb * k1 - a * k2, a * k1 + bb * k2)
    q1 += _TWO_PI * _rint((c1 - q1) * _INV_TWO_PI)
    q3 = phi - q1 - q2
    q3 += _TWO_PI * _rint((c3 - q3) * _INV_TWO_PI)
    tol = RANGE_TOL_RAD
    inside = (
        rs.min - tol <= q1 <= rs.max + tol
        and re.min - tol <= q2 <= re.max + tol
        and rw.min - tol <= q3 <= rw.max + tol
    )
    code = OK if inside else OUTSIDE_RANGE
    if abs(s2) < SINGULAR_SIN_TOL or r2 == 0.0:
        code = SINGULAR
    if not reach:
        finite = math.isfinite(px) and math.isfinite(py) and math.isfinite(phi)
        code = UNREACHABLE if finite else NON_FINITE
    return IKOne((q1, q2, q3), code)

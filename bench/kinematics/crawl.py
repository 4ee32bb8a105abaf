"""The preset crawl trajectory: the paper's eq. 4 form with the bench's zero offsets.

Paper eq. 4 (t in s)::

    theta1 = -(pi/3) cos(pi t / 12) - pi/6    amplitude 60 deg, period 24 s, wave -cos
    theta2 =  (pi/4) sin(pi t / 6)            amplitude 45 deg, period 12 s, wave sin
    theta3 = -(pi/4) cos(pi t / 6) + pi/6     amplitude 45 deg, period 12 s, wave -cos

Its zero offsets (-30, 0, +30 deg) put the arm outside Table 1 and are not recoverable, so the
bench keeps the form and replaces the offsets (``trajectory`` in ``assets/device.yaml``)::

    q_i(t) = offset_i + s * amplitude_i * wave_i(2 pi k t / period_i + phase * P / period_i)

i.e. ``q_i = offset_i + s * (theta_i_paper(k t + tau) - paper_offset_i)``, where ``s`` is the
amplitude scale (``default_amplitude_scale``, 0.45 for the reference machine; 0.5 is the
largest that fits the wrist), ``k`` the speed scale and ``P`` the fundamental (longest) period,
24 s. The phase offset is an angle of that fundamental, a time shift
``tau = phase / (2 pi) * P / k``: ``pi`` puts the other side half a crawl cycle later
(alternating mode), the shoulder in anti-phase.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
from numpy.typing import ArrayLike

from bench.device.model import JOINTS, ArmModel, CrawlSpec
from bench.kinematics._arrays import FloatArray
from bench.kinematics.inverse import RANGE_TOL_RAD

Wave = Callable[[FloatArray], tuple[FloatArray, FloatArray, FloatArray]]


def _sin(x: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    s, c = np.sin(x), np.cos(x)
    return s, c, -s


def _cos(x: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    s, c = np.sin(x), np.cos(x)
    return c, -s, -c


_WAVES: dict[str, tuple[float, Wave]] = {
    "sin": (1.0, _sin),
    "-sin": (-1.0, _sin),
    "cos": (1.0, _cos),
    "-cos": (-1.0, _cos),
}


def crawl(
    arm: ArmModel,
    spec: CrawlSpec,
    t: ArrayLike,
    speed_scale: ArrayLike = 1.0,
    amplitude_scale: float | None = None,
    phase_offset_rad: ArrayLike = 0.0,
    check_range: bool = True,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Joint angles, velocities and accelerations (..., 3) of the crawl at times ``t`` (s).

    ``speed_scale`` and ``phase_offset_rad`` broadcast against ``t``. With ``check_range``, a
    trajectory whose extremes (over a whole cycle, not only at ``t``) leave the arm's joint
    ranges raises a ValueError naming the joint.
    """
    scale = spec.default_amplitude_scale if amplitude_scale is None else float(amplitude_scale)
    if not math.isfinite(scale):
        raise ValueError(f"amplitude_scale must be finite, got {amplitude_scale}")
    speed = np.asarray(speed_scale, dtype=np.float64)
    if not (np.isfinite(speed).all() and (speed > 0.0).all()):
        raise ValueError(f"speed_scale must be finite and > 0, got {speed_scale!r}")
    waves = [_wave(name) for name in spec.waves]
    if check_range:
        _check_range(arm, spec, scale)
    tt = np.asarray(t, dtype=np.float64)
    phase = np.asarray(phase_offset_rad, dtype=np.float64)
    shape = np.broadcast_shapes(tt.shape, speed.shape, phase.shape)
    fundamental = max(spec.periods_s)
    q, qd, qdd = (np.empty((*shape, 3)) for _ in range(3))
    for i, ((sign, wave), period) in enumerate(zip(waves, spec.periods_s, strict=True)):
        omega = 2.0 * math.pi * speed / period
        w, wd, wdd = wave(omega * tt + phase * (fundamental / period))
        amp = sign * scale * spec.amplitudes_rad[i]
        q[..., i] = spec.offsets_rad[i] + amp * w
        qd[..., i] = amp * omega * wd
        qdd[..., i] = amp * omega**2 * wdd
    return q, qd, qdd


def max_amplitude_scale(arm: ArmModel, spec: CrawlSpec) -> float:
    """The largest amplitude scale whose crawl stays inside every joint range of ``arm``."""
    best = math.inf
    for name, rng, off, amp in zip(
        JOINTS, arm.ranges.as_tuple(), spec.offsets_rad, spec.amplitudes_rad, strict=True
    ):
        if not rng.contains(off, RANGE_TOL_RAD):
            raise ValueError(
                f"crawl offset of the {name} ({math.degrees(off):g} deg) is outside its range "
                f"[{math.degrees(rng.min):g}, {math.degrees(rng.max):g}] deg"
            )
        if amp != 0.0:
            best = min(best, max(rng.max - off, 0.0) / abs(amp), max(off - rng.min, 0.0) / abs(amp))
    return best


def _check_range(arm: ArmModel, spec: CrawlSpec, scale: float) -> None:
    for name, rng, off, amp in zip(
        JOINTS, arm.ranges.as_tuple(), spec.offsets_rad, spec.amplitudes_rad, strict=True
    ):
        lo, hi = off - abs(scale * amp), off + abs(scale * amp)
        if lo < rng.min - RANGE_TOL_RAD or hi > rng.max + RANGE_TOL_RAD:
            worst = lo if rng.min - lo > hi - rng.max else hi
            try:
                fits = f"; the largest scale that fits is {max_amplitude_scale(arm, spec):.4g}"
            except ValueError:
                fits = ""
            raise ValueError(
                f"crawl trajectory leaves the {name} range "
                f"[{math.degrees(rng.min):g}, {math.degrees(rng.max):g}] deg: it reaches "
                f"{math.degrees(worst):.4g} deg (swing {math.degrees(lo):.4g} to "
                f"{math.degrees(hi):.4g} deg at amplitude_scale {scale:g}){fits}"
            )


def _wave(name: str) -> tuple[float, Wave]:
    try:
        return _WAVES[name]
    except KeyError:
        raise ValueError(f"unknown crawl wave '{name}' (known: {', '.join(_WAVES)})") from None

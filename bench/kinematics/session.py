"""Session motions: what the joints and the tail stage must do, as pure functions of time.

The requirements (``assets/requirements.yaml``: REQ-MOT-001..005, REQ-SAFE-010, REQ-BEND-001)
state these motions; this module is their arithmetic. The scenario oracles predict the measured
motion from it with the requirements' ramp times, and the reference controller turns it into
setpoints. Nothing here knows a firmware.

Crawl sessions follow the eq. 4 crawl (:func:`bench.kinematics.crawl`) on a *warped* time
``tau(t)``: ``tau'`` rises from 0 to the speed scale along a quintic over ``ramp_s`` and falls
back to 0 the same way at the end, so the machine starts and stops on the crawl's own path with
zero velocity and acceleration (no setpoint jumps) and the path is eq. 4's at every speed.
A session of N repetitions runs ``tau`` from 0 to ``N * P`` (P = 24 s, the fundamental period);
its full speed lasts from ``ramp_s`` to ``N * P / speed``, and it ends ``ramp_s`` later at the
pose it started from.

A patient's range of motion narrows a joint's allowed interval (machine range intersected with
the ROM); a joint whose default crawl does not fit is re-centred as close to the default offset as
fits and its amplitude is cut to the interval's half span.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from bench.device.model import JOINTS, ArmModel, CrawlSpec, JointRanges, Range
from bench.kinematics import crawl, fk, jacobian
from bench.kinematics.single import Vec3, crawl_one, fk_one, handle_velocity_one

FloatArray = np.ndarray

SIDE_PHASE_RAD = {"sync": (0.0, 0.0), "alternating": (0.0, math.pi)}


def quintic_step(u: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
    """s(u) = 10u^3 - 15u^4 + 6u^5 on [0, 1] (clamped), with ds/du and d2s/du2."""
    x = np.clip(np.asarray(u, dtype=float), 0.0, 1.0)
    s = x**3 * (10.0 + x * (-15.0 + 6.0 * x))
    ds = 30.0 * x**2 * (1.0 - x) ** 2
    dds = 60.0 * x * (1.0 - x) * (1.0 - 2.0 * x)
    return s, ds, dds


def quintic_step_at(u: float) -> tuple[float, float, float]:
    """:func:`quintic_step` at one ``u``, in plain floats (the controller's cycle)."""
    x = min(max(float(u), 0.0), 1.0)  # NaN stays NaN, as in np.clip
    s = x**3 * (10.0 + x * (-15.0 + 6.0 * x))
    ds = 30.0 * x**2 * (1.0 - x) ** 2
    dds = 60.0 * x * (1.0 - x) * (1.0 - 2.0 * x)
    return s, ds, dds


def _quintic_integral(u: FloatArray) -> FloatArray:
    """Integral of s from 0 to u (u in [0, 1]): 2.5u^4 - 3u^5 + u^6."""
    return u**4 * (2.5 + u * (-3.0 + u))


def quintic_integral_at(u: float) -> float:
    """:func:`_quintic_integral` at one ``u``, in plain floats."""
    return u**4 * (2.5 + u * (-3.0 + u))


def stop_ramp_at(t: float, dur: float, rise_s: float) -> tuple[float, float]:
    """A stop from speed v0 to rest in ``dur`` whose deceleration rises linearly over
    ``rise_s``, holds, and falls over ``rise_s`` again (the peak deceleration v0 / (dur -
    rise_s) over most of the stop, where a quintic of the same length peaks at 1.875 v0 / dur):
    at time ``t`` after its start, the share of v0 left and the distance gone in units of v0
    times a second (position = p0 + v0 * distance, velocity = v0 * share). ``dur`` >= 2
    ``rise_s`` > 0; ``t`` is clipped into [0, dur]."""
    t = min(max(t, 0.0), dur)
    hold = dur - rise_s  # the integral of the unit deceleration over the whole stop
    if t <= rise_s:
        area = t * t / (2.0 * rise_s)
        moment = t * t * t / (6.0 * rise_s)
    elif t <= hold:
        d = t - rise_s
        area = rise_s / 2.0 + d
        moment = rise_s * rise_s / 6.0 + rise_s / 2.0 * d + d * d / 2.0
    else:
        d = hold - rise_s
        w = dur - t
        area = hold - w * w / (2.0 * rise_s)
        moment = (rise_s * rise_s / 6.0 + rise_s / 2.0 * d + d * d / 2.0 + hold * (t - hold)
                  - (rise_s * rise_s * rise_s - w * w * w) / (6.0 * rise_s))  # fmt: skip
    return 1.0 - area / hold, t - moment / hold


def fit_to_rom(
    arm: ArmModel, spec: CrawlSpec, rom: JointRanges | None, amplitude_scale: float | None = None
) -> tuple[ArmModel, CrawlSpec]:
    """The arm bounded by machine range and ROM, and the crawl spec adjusted to fit it.

    Raises ValueError naming the joint when its ROM does not overlap the machine range.
    """
    scale = spec.default_amplitude_scale if amplitude_scale is None else amplitude_scale
    if rom is None:
        return arm, spec
    ranges: list[Range] = []
    offsets: list[float] = []
    amps: list[float] = []
    for name, mach, pat, off, amp in zip(
        JOINTS,
        arm.ranges.as_tuple(),
        rom.as_tuple(),
        spec.offsets_rad,
        spec.amplitudes_rad,
        strict=True,
    ):
        lo, hi = max(mach.min, pat.min), min(mach.max, pat.max)
        if lo > hi:
            raise ValueError(
                f"{name} range of motion [{math.degrees(pat.min):g}, {math.degrees(pat.max):g}] "
                f"deg does not overlap the machine range [{math.degrees(mach.min):g}, "
                f"{math.degrees(mach.max):g}] deg"
            )
        half = min(scale * amp, 0.5 * (hi - lo))
        centre = min(max(off, lo + half), hi - half)
        ranges.append(Range(lo, hi))
        offsets.append(centre)
        amps.append(half / scale if scale > 0 else 0.0)
    new_arm = dataclasses.replace(arm, ranges=JointRanges(*ranges))
    new_spec = dataclasses.replace(
        spec,
        offsets_rad=(offsets[0], offsets[1], offsets[2]),
        amplitudes_rad=(amps[0], amps[1], amps[2]),
    )
    return new_arm, new_spec


@dataclass
class CrawlPlan:
    """A crawl session on warped time; ``request_stop`` starts the stop ramp early."""

    arm: ArmModel
    spec: CrawlSpec
    speed_scale: float = 1.0
    repetitions: int = 1
    alternating: bool = False
    ramp_s: float = 2.0
    amplitude_scale: float | None = None
    rom: JointRanges | None = None

    def __post_init__(self) -> None:
        if not (self.speed_scale > 0 and math.isfinite(self.speed_scale)):
            raise ValueError(f"speed scale must be > 0, got {self.speed_scale}")
        if self.repetitions < 1:
            raise ValueError(f"repetitions must be >= 1, got {self.repetitions}")
        if self.ramp_s <= 0:
            raise ValueError(f"ramp_s must be > 0, got {self.ramp_s}")
        self.arm, self.spec = fit_to_rom(self.arm, self.spec, self.rom, self.amplitude_scale)
        # raises ValueError naming the joint when the trajectory leaves the allowed range
        crawl(self.arm, self.spec, 0.0, amplitude_scale=self.amplitude_scale)
        self.period_s = max(self.spec.periods_s)
        v = self.speed_scale
        # the natural end: tau reaches N * P exactly when the stop ramp is over
        self._stop_t = self.repetitions * self.period_s / v
        self._stop_tau = self.repetitions * self.period_s - 0.5 * v * self.ramp_s
        self._stop_rate = v
        self._stop_len = self.ramp_s
        if self._stop_t < self.ramp_s:
            raise ValueError(
                f"{self.repetitions} repetition(s) at speed {v:g} last {self._stop_t:.2f} s, "
                f"shorter than the {self.ramp_s:g} s start ramp"
            )

    @property
    def phases_rad(self) -> tuple[float, float]:
        return SIDE_PHASE_RAD["alternating" if self.alternating else "sync"]

    @property
    def duration_s(self) -> float:
        return self._stop_t + self._stop_len

    @property
    def stop_time_s(self) -> float:
        return self._stop_t

    def request_stop(self, t: float, ramp_s: float | None = None) -> None:
        """Begin the stop ramp at ``t`` (no-op when the plan already stops earlier).

        The ramp lasts ``ramp_s`` (default: the plan's) scaled by the rate the crawl has at
        ``t``, so a stop during the start ramp is as gentle as one at full speed; safety stops
        pass a shorter ``ramp_s``.
        """
        if t >= self._stop_t:
            return
        tau, rate, _ = self.wave_time(t)
        rate_f = float(rate)
        self._stop_t = t
        self._stop_tau = float(tau)
        self._stop_rate = rate_f
        ramp = self.ramp_s if ramp_s is None else ramp_s
        self._stop_len = max(ramp * rate_f / self.speed_scale, 1e-3)

    def wave_time(self, t: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
        """tau(t) and its first two derivatives (vectorised over t)."""
        t = np.asarray(t, dtype=float)
        if t.size == 1:
            x = t.item()
            if self.ramp_s <= x < self._stop_t:
                # full speed (the controller's every cycle): what the general case's np.where
                # calls pick there, computed alone
                v = self.speed_scale
                return np.asarray(v * (t - 0.5 * self.ramp_s)), np.full_like(t, v), np.zeros_like(t)
        return self._wave_time(t)

    def _wave_time(self, t: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        v, tr = self.speed_scale, self.ramp_s
        u_in = np.clip(t / tr, 0.0, 1.0)
        s_in, ds_in, _ = quintic_step(u_in)
        tau = np.where(t < tr, v * tr * _quintic_integral(u_in), v * (t - 0.5 * tr))
        rate = np.where(t < tr, v * s_in, v)
        acc = np.where(t < tr, v * ds_in / tr, 0.0)
        # the stop ramp
        w, ts, tl = self._stop_rate, self._stop_t, self._stop_len
        u_out = np.clip((t - ts) / tl, 0.0, 1.0)
        s_out, ds_out, _ = quintic_step(u_out)
        after = t >= ts
        tau = np.where(after, self._stop_tau + w * tl * (u_out - _quintic_integral(u_out)), tau)
        rate = np.where(after, w * (1.0 - s_out), rate)
        acc = np.where(after, -w * ds_out / tl, acc)
        before = t < 0
        tau = np.where(before, 0.0, tau)
        rate = np.where(before, 0.0, rate)
        acc = np.where(before, 0.0, acc)
        return tau, rate, acc

    def joints(self, t: ArrayLike, side: int) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Joint angles, velocities, accelerations of side 0 (left) or 1 (right) at times t."""
        tau, rate, acc = self.wave_time(t)
        q, dq, ddq = crawl(
            self.arm,
            self.spec,
            tau,
            amplitude_scale=self.amplitude_scale,
            phase_offset_rad=self.phases_rad[side],
            check_range=False,
        )
        qd = dq * rate[..., None]
        qdd = ddq * (rate**2)[..., None] + dq * acc[..., None]
        return q, qd, qdd

    def cycles(self, t: ArrayLike) -> FloatArray:
        """Completed crawl cycles at t (whole repetitions of the fundamental period)."""
        tau, _, _ = self.wave_time(t)
        return np.floor(tau / self.period_s + 1e-9)

    def handle(self, t: ArrayLike, side: int) -> tuple[FloatArray, FloatArray]:
        """Handle pose [px, py, phi] in the chain frame and its velocity, at times t."""
        t = np.asarray(t, dtype=float)
        if t.size == 1:  # one time: the plain-float path, shaped like the vectorised one
            pose1, vel1 = self.handle_at(t.item(), side)
            return np.array(pose1).reshape(*t.shape, 3), np.array(vel1).reshape(*t.shape, 3)
        q, qd, _ = self.joints(t, side)
        pose = fk(self.arm, q)
        vel = np.einsum("...ij,...j->...i", jacobian(self.arm, q), qd)
        return pose, vel

    # -- one time, in plain floats: the controller's every cycle ----------------------------
    def wave_time_at(self, t: float) -> tuple[float, float, float]:
        """:meth:`wave_time` at one time ``t``, as floats (equal to rounding)."""
        if t < 0:
            return 0.0, 0.0, 0.0
        if t >= self._stop_t:
            w, ts, tl = self._stop_rate, self._stop_t, self._stop_len
            u = min(max((t - ts) / tl, 0.0), 1.0)
            s, ds, _ = quintic_step_at(u)
            integral = quintic_integral_at(u)
            return self._stop_tau + w * tl * (u - integral), w * (1.0 - s), -w * ds / tl
        v, tr = self.speed_scale, self.ramp_s
        if t < tr:
            u = min(max(t / tr, 0.0), 1.0)
            s, ds, _ = quintic_step_at(u)
            return v * tr * quintic_integral_at(u), v * s, v * ds / tr
        return v * (t - 0.5 * tr), v, 0.0  # full speed (and NaN, as the vectorised where)

    def joints_at(self, t: float, side: int) -> tuple[Vec3, Vec3, Vec3]:
        """:meth:`joints` at one time ``t``: angles, velocities, accelerations as tuples."""
        tau, rate, acc = self.wave_time_at(t)
        q, dq, ddq = crawl_one(
            self.arm,
            self.spec,
            tau,
            amplitude_scale=self.amplitude_scale,
            phase_offset_rad=self.phases_rad[side],
        )
        r2 = rate**2
        qd = (dq[0] * rate, dq[1] * rate, dq[2] * rate)
        qdd = (ddq[0] * r2 + dq[0] * acc, ddq[1] * r2 + dq[1] * acc, ddq[2] * r2 + dq[2] * acc)
        return q, qd, qdd

    def handle_at(self, t: float, side: int) -> tuple[Vec3, Vec3]:
        """:meth:`handle` at one time ``t``: pose and velocity as tuples."""
        q, qd, _ = self.joints_at(t, side)
        return fk_one(self.arm, q), handle_velocity_one(self.arm, q, qd)


def quintic_move_time(distance: float, max_speed: float, max_accel: float) -> float:
    """Shortest quintic-step duration for ``distance`` within a speed and acceleration limit.

    A quintic step over T peaks at 1.875 D / T in speed and 5.7735 D / T^2 in acceleration.
    """
    d = abs(distance)
    if d == 0.0:
        return 0.0
    return max(1.875 * d / max_speed, math.sqrt(5.773502691896258 * d / max_accel))


@dataclass(frozen=True)
class BendPlan:
    """Lateral-bend correction: 0 -> +bend, hold, -> 0, -> -bend, hold, -> 0, repeated.

    Each move is a quintic step sized to the stage's speed and acceleration limits (with the
    given margin), so the stepper is never asked for more than it can do.
    """

    bend_rad: float
    hold_s: float
    repetitions: int
    max_speed_rad_s: float
    max_accel_rad_s2: float
    margin: float = 0.8

    @property
    def move_s(self) -> float:
        return quintic_move_time(
            self.bend_rad, self.margin * self.max_speed_rad_s, self.margin * self.max_accel_rad_s2
        )

    def _segments(self) -> list[tuple[float, float, float]]:
        """(duration, start angle, end angle) for every move and hold."""
        b, m, h = self.bend_rad, self.move_s, self.hold_s
        one = [(m, 0.0, b), (h, b, b), (m, b, 0.0), (m, 0.0, -b), (h, -b, -b), (m, -b, 0.0)]
        return one * self.repetitions

    @property
    def duration_s(self) -> float:
        return sum(seg[0] for seg in self._segments())

    def angle(self, t: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """Stage angle and velocity at times t."""
        t = np.asarray(t, dtype=float)
        ang = np.zeros_like(t)
        vel = np.zeros_like(t)
        t0 = 0.0
        for dur, a0, a1 in self._segments():
            inside = (t >= t0) & (t < t0 + dur)
            if dur > 0:
                s, ds, _ = quintic_step((t - t0) / dur)
                ang = np.where(inside, a0 + (a1 - a0) * s, ang)
                vel = np.where(inside, (a1 - a0) * ds / dur, vel)
            t0 += dur
        return ang, vel

    def targets(self) -> list[float]:
        """The bend angles the plan holds, in order (for the oracle)."""
        return [a1 for dur, a0, a1 in self._segments() if a0 == a1]

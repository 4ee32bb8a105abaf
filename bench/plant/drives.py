"""Simulated drives: a vectorised bank of position-loop drives and a stepper with a step generator.

Both work in load units (m or rad at the axis) and return the effort to apply to the joint, so the
plant can hand one torque vector to the physics per step. Nothing here knows about PyBullet.

Position drives (the handle servos and the setup actuators) run a cascade inside the drive:
position P loop with velocity feed-forward -> velocity limit -> velocity PI loop -> torque (force)
limit, on a quantised encoder; the axis has Coulomb and viscous friction. A disabled or faulted
drive engages its holding brake (a force-limited clamp at the position where it engaged).

The stepper's electromagnetic torque is ``-T(w) sin(N_r (theta_rotor - theta_cmd))`` with N_r rotor
teeth (50 for 1.8 deg steps): overload makes the rotor slip whole electrical cycles, so the step
count and the true angle disagree afterwards. ``T(w)`` falls from the holding torque at standstill
to the pull-out torque at the maximum step rate.
"""

from __future__ import annotations

import contextlib
import importlib
import logging
import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from bench.plant.api import DriveFault, DriveStatus


def _clip_ufunc() -> Any:
    """The clip ufunc itself: np.clip's Python wrapper costs more than the arithmetic here."""
    for name in ("numpy._core.umath", "numpy.core.umath"):
        with contextlib.suppress(ImportError):
            fn = getattr(importlib.import_module(name), "clip", None)
            if fn is not None:
                return fn
    return np.clip  # pragma: no cover


uclip = _clip_ufunc()

log = logging.getLogger(__name__)

FloatArray = NDArray[np.float64]

# Int forms of the enums for the per-call paths: comparing a numpy value with an IntEnum member
# makes numpy look up __array_*__ attributes through the slow EnumType.__getattr__ (~3 us), and
# every IntFlag ``|`` or ``DriveFault(code)`` builds or looks up an enum object. Status bits are
# collected as ints and turned into a DriveStatus once, from a table.
FAULT_NONE = int(DriveFault.NONE)
FAULT_ESTOP = int(DriveFault.ESTOP)
_DISABLED = int(DriveStatus.DISABLED)
_TORQUE_LIMIT = int(DriveStatus.TORQUE_LIMIT)
_VELOCITY_LIMIT = int(DriveStatus.VELOCITY_LIMIT)
_POSITION_LIMIT = int(DriveStatus.POSITION_LIMIT)
_FAULT = int(DriveStatus.FAULT)
_LOST_STEPS = int(DriveStatus.LOST_STEPS)
LIMIT_SWITCH_BIT = int(DriveStatus.LIMIT_SWITCH)
STATUS_OF_BITS = tuple(DriveStatus(b) for b in range(sum(int(f) for f in DriveStatus) + 1))
FAULT_OF_CODE = {int(f): f for f in DriveFault}

# Setpoints are extrapolated with the velocity feed-forward for at most this long after a command
# (interpolated position mode), so a controller at 100 Hz still gives a smooth demand.
EXTRAPOLATION_HORIZON_S = 0.02


@dataclass(frozen=True)
class DriveParams:
    """Per-axis parameters of a position drive, in load units (m or rad; N or N m)."""

    name: str
    ratio: float  # motor rad per load unit: motor torque = load effort / ratio
    effort_limit: float  # peak effort at the load
    speed_limit: float  # at the load
    loop_counts_per_unit: float  # feedback encoder resolution used by the loop
    read_counts_per_unit: float  # resolution of the reported position
    coulomb: float  # friction effort at the load
    viscous: float  # effort per unit speed at the load
    inertia: float  # moved mass / inertia at the load, for gain design and friction smoothing
    travel_min: float
    travel_max: float
    bandwidth_rad_s: float  # velocity-loop bandwidth
    brake_effort: float  # holding brake limit
    effort_unit_is_motor: bool  # report effort as motor torque (servo) or load force (setup axis)
    driven: bool = True
    profile_speed: float = 0.0  # > 0: the drive ramps to each new target at this speed (setup axes)

    @classmethod
    def idle(cls, name: str) -> DriveParams:
        """A joint without a drive in the bank's vector (zero output, never braked)."""
        return cls(name, 1.0, 0.0, 0.0, 1e9, 1e9, 0.0, 0.0, 1.0, -1e9, 1e9, 0.0, 0.0, False, False)


class DriveBank:
    """All position drives of the plant, stepped together."""

    def __init__(self, params: list[DriveParams], dt_s: float) -> None:
        self.params = params
        self.names = [p.name for p in params]
        self.index = {p.name: i for i, p in enumerate(params)}
        self.dt = dt_s
        n = len(params)
        a = np.array
        self.ratio = a([p.ratio for p in params], dtype=float)
        self.umax = a([p.effort_limit for p in params], dtype=float)
        self.vmax = a([p.speed_limit for p in params], dtype=float)
        self.loop_cpu = a([p.loop_counts_per_unit for p in params], dtype=float)
        self.read_cpu = a([p.read_counts_per_unit for p in params], dtype=float)
        self.coulomb = a([p.coulomb for p in params], dtype=float)
        self.viscous = a([p.viscous for p in params], dtype=float)
        inertia = a([p.inertia for p in params], dtype=float)
        self.lo = a([p.travel_min for p in params], dtype=float)
        self.hi = a([p.travel_max for p in params], dtype=float)
        wv = a([p.bandwidth_rad_s for p in params], dtype=float)
        # velocity PI with its zero at wv/4, position P at wv/4: a well-damped cascade
        self.kv = inertia * wv
        self.kp = 0.25 * wv
        self.kiv_dt = self.kv * 0.25 * wv * dt_s
        # Coulomb friction as a smooth sign: slope kept well inside the explicit-step stability
        self.inv_veps = 1.0 / np.maximum(self.coulomb * dt_s / (0.2 * inertia), 1e-9)
        # brake: stiff clamp with critical damping, limited to the brake effort
        wb = 0.1 / dt_s
        self.kb = inertia * wb * wb
        self.cb = 2.0 * inertia * wb
        self.brake_max = a([p.brake_effort for p in params], dtype=float)
        self.motor_effort = a([p.effort_unit_is_motor for p in params], dtype=bool)
        self.driven = a([p.driven for p in params], dtype=bool)
        self.profile_step = a([p.profile_speed * dt_s for p in params], dtype=float)
        self.target = np.zeros(n)  # profiled axes: where the ramp goes
        self.moving: set[int] = set()  # profiled axes on their ramp
        self.profile_sat = np.zeros(n, dtype=bool)
        self.inv_loop_cpu = 1.0 / self.loop_cpu
        self.vel_per_count = self.inv_loop_cpu / dt_s
        self.kp_per_count = self.kp * self.inv_loop_cpu
        self.nvmax = -self.vmax
        self.numax = -self.umax
        # per-drive constants as Python floats for the per-call paths (indexing a numpy array
        # costs more than the arithmetic): command, then the readings
        self._cmd_consts = list(
            zip(
                self.lo.tolist(),
                self.hi.tolist(),
                self.vmax.tolist(),
                self.kp.tolist(),
                self.profile_step.tolist(),
                strict=True,
            )
        )
        self._umax_f = self.umax.tolist()
        self._vmax_f = self.vmax.tolist()
        self.read_cpu_f = self.read_cpu.tolist()
        # reported effort = effort / ratio (servo: motor torque) or effort (setup axis: force)
        self._effort_div = [
            r if m else None
            for r, m in zip(self.ratio.tolist(), self.motor_effort.tolist(), strict=True)
        ]
        # state
        self.sp = np.zeros(n)  # position demand (extrapolated with vff after a command)
        self.sp_term = np.zeros(n)  # kp * sp + vff, the demand's part of the velocity command
        self.vff = np.zeros(n)
        self.vff_dt = np.zeros(n)  # vff * dt while extrapolating, else 0
        self.expiry = np.zeros(n, dtype=np.int64)  # step at which extrapolation stops
        self.next_expiry = -1  # earliest pending expiry (-1: none)
        self.steps = 0
        self.integ = np.zeros(n)
        self.counts = np.zeros(n)  # feedback encoder counts (float)
        self.vel_meas = np.zeros(n)
        self.effort = np.zeros(n)  # drive output at the load (motor effort * ratio, or brake)
        self.v_raw = np.zeros(n)  # velocity demand before its limit (for the status flags)
        self.u_raw = np.zeros(n)  # effort demand before its limit
        self.brake_pos = np.zeros(n)
        self.enabled = np.zeros(n, dtype=bool)
        self.active = np.zeros(n, dtype=bool)  # enabled, powered and not faulted
        self.all_active = False
        self.fault = np.zeros(n, dtype=np.int64)
        self.flag_pos = np.zeros(n, dtype=bool)
        self.powered = True
        self._h_steps = max(1, int(round(EXTRAPOLATION_HORIZON_S / dt_s)))

    # --- commands (off the hot path) ------------------------------------------------------
    def reset_state(self, positions: FloatArray) -> None:
        """Power-up at ``positions``: disabled, brakes holding there, setpoints there."""
        self.sp[:] = positions
        self.vff[:] = 0.0
        self.vff_dt[:] = 0.0
        self.expiry[:] = 0
        self.next_expiry = -1
        self.steps = 0
        self.integ[:] = 0.0
        self.sense(positions)
        self.sp_term = self.kp * self.sp
        self.target[:] = positions
        self.moving.clear()
        self.profile_sat[:] = False
        self.effort[:] = 0.0
        self.v_raw[:] = 0.0
        self.u_raw[:] = 0.0
        self.brake_pos[:] = positions
        self.enabled[:] = False
        self.fault[:] = FAULT_NONE
        self.flag_pos[:] = False
        self.powered = True
        self._update_active()

    def command(self, i: int, position: float, velocity: float) -> None:
        if not (math.isfinite(position) and math.isfinite(velocity)):
            if self.fault[i] == FAULT_NONE:
                log.warning(
                    "drive %s: invalid command (%r, %r): fault", self.names[i], position, velocity
                )
            self._set_fault(i, DriveFault.INVALID_COMMAND)
            return
        lo, hi, vmax, kp, profile_step = self._cmd_consts[i]
        clamped = min(max(position, lo), hi)
        self.flag_pos[i] = clamped != position
        if profile_step > 0.0:
            self.target[i] = clamped
            if clamped != self.sp[i]:
                self.moving.add(i)
            return
        vff = 0.0 if clamped != position else min(max(velocity, -vmax), vmax)
        self.sp[i] = clamped
        self.vff[i] = vff
        self.vff_dt[i] = vff * self.dt
        self.sp_term[i] = kp * clamped + vff
        if vff != 0.0:
            expiry = self.steps + self._h_steps
            self.expiry[i] = expiry
            if self.next_expiry < 0 or expiry < self.next_expiry:
                self.next_expiry = expiry

    def enable(self, i: int, on: bool, position: float) -> None:
        if bool(on) == bool(self.enabled[i]):
            return  # nothing changes (an enabled drive is never faulted: _set_fault disables it)
        if on and self.fault[i] == FAULT_NONE and self.powered:
            # bumpless: demand = actual, integrator takes over the brake's holding effort
            self.sp[i] = min(max(position, self.lo[i]), self.hi[i])
            self.vff[i] = 0.0
            self.vff_dt[i] = 0.0
            self.sp_term[i] = self.kp[i] * self.sp[i]
            self.target[i] = self.sp[i]
            self.moving.discard(i)
            self.integ[i] = min(max(self.effort[i], -self.umax[i]), self.umax[i])
        if not on:
            self.brake_pos[i] = position
        self.enabled[i] = bool(on) and self.fault[i] == FAULT_NONE
        self._update_active()

    def reset_fault(self, i: int) -> None:
        if self.fault[i] == FAULT_ESTOP and not self.powered:
            return
        self.fault[i] = FAULT_NONE
        self._update_active()

    def set_power(self, on: bool, positions: FloatArray) -> None:
        """E-stop: cut power (fault every drive, brakes engage) or restore it."""
        self.powered = on
        if not on:
            for i in np.flatnonzero(self.driven):
                self._set_fault(int(i), DriveFault.ESTOP, float(positions[i]))
        self._update_active()

    def _set_fault(self, i: int, code: DriveFault, position: float | None = None) -> None:
        if self.active[i] or self.enabled[i]:
            self.brake_pos[i] = self.position(i) if position is None else position
        if self.fault[i] == FAULT_NONE:
            self.fault[i] = int(code)
        self.enabled[i] = False
        self._update_active()

    def _update_active(self) -> None:
        self.active[:] = (self.enabled & (self.fault == FAULT_NONE) & self.powered) | ~self.driven
        self.all_active = bool(self.active.all())

    # --- hot path -------------------------------------------------------------------------
    def update(self, q: FloatArray, qd: FloatArray) -> FloatArray:
        """Sense the new joint state, then return the effort to apply at each joint for the next
        step (drive output minus Coulomb friction). ``q`` and ``qd`` are the true state: the
        loop sees only its encoder, the brakes and the friction see the truth."""
        # encoder: counts, velocity from the count difference
        cnt = q * self.loop_cpu
        np.floor(cnt, out=cnt)
        vm = cnt - self.counts
        vm *= self.vel_per_count
        self.vel_meas = vm
        self.counts = cnt
        self.steps += 1
        if self.next_expiry >= 0:
            self.sp += self.vff_dt
            np.minimum(np.maximum(self.sp, self.lo), self.hi, out=self.sp)
            self.sp_term = self.kp * self.sp + self.vff
            if self.steps >= self.next_expiry:
                self._expire()
        if self.moving:
            self._ramp()
        # cascade: position P (+ feed-forward) -> velocity limit -> velocity PI -> effort limit
        v = self.sp_term - self.kp_per_count * cnt
        self.v_raw = v
        v = uclip(v, self.nvmax, self.vmax)
        v -= vm
        u = self.kv * v
        u += self.integ
        self.u_raw = u
        u = uclip(u, self.numax, self.umax)
        v *= self.kiv_dt
        self.integ += v
        if not self.steps & 15:  # integrator clamped to the effort limit (anti-windup)
            uclip(self.integ, self.numax, self.umax, out=self.integ)
        if not self.all_active:
            brake = self.kb * (self.brake_pos - q) - self.cb * qd
            np.minimum(np.maximum(brake, -self.brake_max), self.brake_max, out=brake)
            np.copyto(u, brake, where=~self.active)
            self.integ *= self.active  # a disabled drive forgets its integral
        self.effort = u
        f = qd * self.inv_veps
        np.tanh(f, out=f)
        f *= self.coulomb
        return u - f

    def _ramp(self) -> None:
        """Advance the profiled axes' demand towards their targets (off the common path)."""
        for i in list(self.moving):
            if not self.active[i]:
                continue
            step = float(self.profile_step[i])
            d = min(max(float(self.target[i] - self.sp[i]), -step), step)
            self.sp[i] += d
            self.profile_sat[i] = abs(d) >= step
            self.vff[i] = d / self.dt
            if self.sp[i] == self.target[i]:
                self.moving.discard(i)
                self.vff[i] = 0.0
                self.profile_sat[i] = False
            self.sp_term[i] = self.kp[i] * self.sp[i] + self.vff[i]

    def _expire(self) -> None:
        done = self.expiry <= self.steps
        self.vff_dt[done] = 0.0
        self.vff[done] = 0.0
        self.sp_term = self.kp * self.sp + self.vff
        pending = self.expiry[(self.expiry > self.steps) & (self.vff_dt != 0.0)]
        self.next_expiry = int(pending.min()) if pending.size else -1

    def sense(self, q: FloatArray) -> None:
        """Set the encoder to the state ``q`` (at power-up)."""
        self.counts = np.floor(q * self.loop_cpu)
        self.vel_meas = np.zeros_like(q)

    # --- readings ---------------------------------------------------------------------------
    def status(self, i: int) -> DriveStatus:
        return STATUS_OF_BITS[self.status_bits(i)]

    def status_bits(self, i: int) -> int:
        """:meth:`status` as an int."""
        if self.active[i]:
            bits = 0
            if abs(self.u_raw[i]) > self._umax_f[i]:
                bits = _TORQUE_LIMIT
            if abs(self.v_raw[i]) > self._vmax_f[i] or self.profile_sat[i]:
                bits |= _VELOCITY_LIMIT
        else:
            bits = _DISABLED
        if self.flag_pos[i]:
            bits |= _POSITION_LIMIT
        if self.fault[i] != FAULT_NONE:
            bits |= _FAULT
        return bits

    def position(self, i: int) -> float:
        """The feedback encoder's position of drive ``i``."""
        return float(self.counts[i] * self.inv_loop_cpu[i])

    def read_counts(self, i: int, q: float) -> int:
        return math.floor(q * self.read_cpu_f[i])

    def reported_effort(self, i: int) -> float:
        e = float(self.effort[i])
        div = self._effort_div[i]
        return e if div is None else e / div

    def reading(self, i: int, q: float) -> tuple[float, float, float, int, int, int]:
        """Everything drive ``i`` reports with its joint at ``q``, in one call: position,
        velocity, effort, counts (as :meth:`read_counts`), status bits, fault code."""
        cpu = self.read_cpu_f[i]
        counts = math.floor(q * cpu)
        e = float(self.effort[i])
        div = self._effort_div[i]
        return (
            counts / cpu,
            float(self.vel_meas[i]),
            e if div is None else e / div,
            counts,
            self.status_bits(i),
            int(self.fault[i]),
        )


@dataclass(frozen=True)
class StepperParams:
    steps_per_rev: int
    microsteps: int
    max_step_rate_hz: float  # microsteps per second
    max_accel_hz_s: float  # microsteps per second squared
    pull_out_torque_Nm: float
    holding_torque_Nm: float
    gear_ratio: float  # motor revolutions per load revolution
    load_inertia: float  # at the load, including the reflected rotor
    travel_min: float  # at the load, rad
    travel_max: float
    rotor_teeth: int = 50  # 1.8 deg hybrid stepper: 200 full steps = 50 electrical cycles


class Stepper:
    """Open-loop stepper: a step generator (rate and acceleration limited) and the rotor field.

    The drive knows only its microstep count; ``lost_steps`` is its stall detection (the rotor
    left the commanded electrical cycle), which latches until ``reset_fault`` re-homes the count.
    """

    def __init__(self, p: StepperParams, dt_s: float) -> None:
        self.p = p
        self.dt = dt_s
        self.usteps_per_rev = p.steps_per_rev * p.microsteps
        self.rad_per_ustep = 2.0 * math.pi / self.usteps_per_rev  # at the motor
        self.load_rad_per_ustep = self.rad_per_ustep / p.gear_ratio
        j_motor = p.load_inertia / p.gear_ratio**2
        k = p.holding_torque_Nm * p.rotor_teeth
        self.c_field = 2.0 * 0.3 * math.sqrt(k * j_motor)  # electrical damping, zeta ~ 0.3
        self.slip_angle = math.pi / p.rotor_teeth  # half an electrical cycle
        self.reset_state(0.0)

    def reset_state(self, load_angle: float) -> None:
        self.count = 0
        self.pos = 0.0  # generator position in microsteps (float)
        self.rate = 0.0  # microsteps per second
        self.target = 0
        self.zero_rotor = load_angle * self.p.gear_ratio  # rotor angle at count 0
        self.enabled = False
        self.powered = True
        self.fault = DriveFault.NONE
        self.lost = False
        self.accepted_slip = 0.0
        self.last_err = 0.0
        self.flag_pos = False
        self.flag_vel = False
        self.torque = 0.0

    @property
    def active(self) -> bool:
        return self.enabled and self.powered and self.fault == DriveFault.NONE

    def command(self, position: float, velocity: float) -> None:
        if not (math.isfinite(position) and math.isfinite(velocity)):
            if self.fault == DriveFault.NONE:
                log.warning("stepper: invalid command (%r, %r): fault", position, velocity)
                self.fault = DriveFault.INVALID_COMMAND
            self.enabled = False
            return
        clamped = min(max(position, self.p.travel_min), self.p.travel_max)
        self.flag_pos = clamped != position
        self.target = int(round(clamped / self.load_rad_per_ustep))

    def commanded_rotor(self) -> float:
        return self.zero_rotor + self.count * self.rad_per_ustep

    def control(self, load_angle: float, load_rate: float) -> float:
        """Torque at the load from the field, after advancing the step generator by one step."""
        p = self.p
        dt = self.dt
        if self.active and (self.rate != 0.0 or self.target != self.pos):
            rem = self.target - self.pos
            vmax = p.max_step_rate_hz
            v_stop = math.sqrt(2.0 * p.max_accel_hz_s * abs(rem))
            want = math.copysign(min(vmax, v_stop), rem)
            dv = p.max_accel_hz_s * dt
            self.rate = min(max(want, self.rate - dv), self.rate + dv)
            self.flag_vel = abs(want) >= vmax
            if abs(rem) <= 1.0 and abs(self.rate) <= dv:
                self.pos, self.rate = float(self.target), 0.0
            else:
                self.pos += self.rate * dt
            self.count = int(math.floor(self.pos + 0.5))
        elif not self.active:
            self.rate = 0.0
            self.flag_vel = False
        else:
            self.flag_vel = False
        rotor = load_angle * p.gear_ratio
        rotor_rate = load_rate * p.gear_ratio
        err = rotor - self.commanded_rotor()
        self.last_err = err
        if abs(err - self.accepted_slip) > self.slip_angle and not self.lost:
            self.lost = True
            log.info("stepper: lost steps (rotor %.4f rad from the commanded angle)", err)
        if not self.active:
            self.torque = 0.0
            return 0.0
        w = abs(self.rate) / p.max_step_rate_hz
        amp = p.holding_torque_Nm - (p.holding_torque_Nm - p.pull_out_torque_Nm) * min(w, 1.0)
        field_rate = self.rate * self.rad_per_ustep
        t = -amp * math.sin(p.rotor_teeth * err) - self.c_field * (rotor_rate - field_rate)
        self.torque = t
        return t * p.gear_ratio

    def status(self) -> DriveStatus:
        return STATUS_OF_BITS[self.status_bits()]

    def status_bits(self) -> int:
        """:meth:`status` as an int."""
        bits = (_VELOCITY_LIMIT if self.flag_vel else 0) if self.active else _DISABLED
        if self.flag_pos:
            bits |= _POSITION_LIMIT
        if self.fault != FAULT_NONE:
            bits |= _FAULT
        if self.lost:
            bits |= _LOST_STEPS
        return bits

    def enable(self, on: bool) -> None:
        self.enabled = bool(on) and self.fault == DriveFault.NONE and self.powered
        if self.enabled:
            self.target = self.count
            self.pos = float(self.count)

    def reset_fault(self) -> None:
        """Clear a fault and the lost-steps flag; the count stays as it is (re-home to fix it)."""
        if self.fault == DriveFault.ESTOP and not self.powered:
            return
        self.fault = DriveFault.NONE
        if self.lost:
            # stall detection re-arms on the detent the rotor now sits in; the count stays wrong
            cycle = 2.0 * math.pi / self.p.rotor_teeth
            self.accepted_slip = round(self.last_err / cycle) * cycle
        self.lost = False

    def set_power(self, on: bool) -> None:
        self.powered = on
        if not on:
            if self.fault == DriveFault.NONE:
                self.fault = DriveFault.ESTOP
            self.enabled = False

"""Simulated drives: a bank of position-loop drives and a stepper with a step generator.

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

import logging
import math
from collections.abc import Sequence
from dataclasses import dataclass

from bench.plant.api import DriveFault, DriveStatus

log = logging.getLogger(__name__)

# Int forms of the enums for the per-call paths: every IntFlag ``|`` or ``DriveFault(code)``
# builds or looks up an enum object. Status bits are collected as ints and turned into a
# DriveStatus once, from a table.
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
    """All position drives of the plant, stepped together.

    The bank holds one entry per joint of the plant (joints without a drive are idle entries)
    and works on plain floats, drive by drive: with a handful of drives, numpy's cost per call
    is more than the arithmetic, and compiled (see bench/_compiled.py) these loops run as C.
    """

    def __init__(self, params: list[DriveParams], dt_s: float) -> None:
        self.params = params
        self.names = [p.name for p in params]
        self.index = {p.name: i for i, p in enumerate(params)}
        self.dt = dt_s
        n = len(params)
        self.n = n
        self.ratio = [float(p.ratio) for p in params]
        self.umax = [float(p.effort_limit) for p in params]
        self.vmax = [float(p.speed_limit) for p in params]
        self.loop_cpu = [float(p.loop_counts_per_unit) for p in params]
        self.read_cpu = [float(p.read_counts_per_unit) for p in params]
        self.coulomb = [float(p.coulomb) for p in params]
        self.viscous = [float(p.viscous) for p in params]
        inertia = [float(p.inertia) for p in params]
        self.lo = [float(p.travel_min) for p in params]
        self.hi = [float(p.travel_max) for p in params]
        wv = [float(p.bandwidth_rad_s) for p in params]
        # velocity PI with its zero at wv/4, position P at wv/4: a well-damped cascade
        self.kv = [m * w for m, w in zip(inertia, wv, strict=True)]
        self.kp = [0.25 * w for w in wv]
        self.kiv_dt = [k * 0.25 * w * dt_s for k, w in zip(self.kv, wv, strict=True)]
        # Coulomb friction as a smooth sign: slope kept well inside the explicit-step stability
        self.inv_veps = [
            1.0 / max(c * dt_s / (0.2 * m), 1e-9)
            for c, m in zip(self.coulomb, inertia, strict=True)
        ]
        # brake: stiff clamp with critical damping, limited to the brake effort
        wb = 0.1 / dt_s
        self.kb = [m * wb * wb for m in inertia]
        self.cb = [2.0 * m * wb for m in inertia]
        self.brake_max = [float(p.brake_effort) for p in params]
        self.motor_effort = [bool(p.effort_unit_is_motor) for p in params]
        self.driven = [bool(p.driven) for p in params]
        self.driven_index = [i for i in range(n) if self.driven[i]]
        self.profile_step = [float(p.profile_speed) * dt_s for p in params]
        self.inv_loop_cpu = [1.0 / c for c in self.loop_cpu]
        self.vel_per_count = [c / dt_s for c in self.inv_loop_cpu]
        self.kp_per_count = [k * c for k, c in zip(self.kp, self.inv_loop_cpu, strict=True)]
        self.nvmax = [-v for v in self.vmax]
        self.numax = [-u for u in self.umax]
        # reported effort = effort / ratio (servo: motor torque) or effort (setup axis: force)
        self._effort_div: list[float | None] = [
            r if m else None for r, m in zip(self.ratio, self.motor_effort, strict=True)
        ]
        self._h_steps = max(1, int(round(EXTRAPOLATION_HORIZON_S / dt_s)))
        # state (reset_state sets it)
        zeros = [0.0] * n
        self.target = list(zeros)  # profiled axes: where the ramp goes
        self.moving: set[int] = set()  # profiled axes on their ramp
        self.profile_sat = [False] * n
        self.sp = list(zeros)  # position demand (extrapolated with vff after a command)
        self.sp_term = list(zeros)  # kp * sp + vff, the demand's part of the velocity command
        self.vff = list(zeros)
        self.vff_dt = list(zeros)  # vff * dt while extrapolating, else 0
        self.expiry = [0] * n  # step at which extrapolation stops
        self.next_expiry = -1  # earliest pending expiry (-1: none)
        self.steps = 0
        self.integ = list(zeros)
        self.counts = list(zeros)  # feedback encoder counts (whole numbers, as floats)
        self.vel_meas = list(zeros)
        self.effort = list(zeros)  # drive output at the load (motor effort * ratio, or brake)
        self.v_raw = list(zeros)  # velocity demand before its limit (for the status flags)
        self.u_raw = list(zeros)  # effort demand before its limit
        self.brake_pos = list(zeros)
        self.enabled = [False] * n
        self.active = [False] * n  # enabled, powered and not faulted
        self.all_active = False
        self.fault = [FAULT_NONE] * n
        self.flag_pos = [False] * n
        self.powered = True

    # --- commands (off the hot path) ------------------------------------------------------
    def reset_state(self, positions: Sequence[float]) -> None:
        """Power-up at ``positions``: disabled, brakes holding there, setpoints there."""
        n = self.n
        pos = [float(x) for x in positions]
        self.sp = list(pos)
        self.vff = [0.0] * n
        self.vff_dt = [0.0] * n
        self.expiry = [0] * n
        self.next_expiry = -1
        self.steps = 0
        self.integ = [0.0] * n
        self.sense(pos)
        self.sp_term = [k * x for k, x in zip(self.kp, pos, strict=True)]
        self.target = list(pos)
        self.moving.clear()
        self.profile_sat = [False] * n
        self.effort = [0.0] * n
        self.v_raw = [0.0] * n
        self.u_raw = [0.0] * n
        self.brake_pos = list(pos)
        self.enabled = [False] * n
        self.fault = [FAULT_NONE] * n
        self.flag_pos = [False] * n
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
        clamped = min(max(position, self.lo[i]), self.hi[i])
        self.flag_pos[i] = clamped != position
        if self.profile_step[i] > 0.0:
            self.target[i] = clamped
            if clamped != self.sp[i]:
                self.moving.add(i)
            return
        vmax = self.vmax[i]
        vff = 0.0 if clamped != position else min(max(velocity, -vmax), vmax)
        self.sp[i] = clamped
        self.vff[i] = vff
        self.vff_dt[i] = vff * self.dt
        self.sp_term[i] = self.kp[i] * clamped + vff
        if vff != 0.0:
            expiry = self.steps + self._h_steps
            self.expiry[i] = expiry
            if self.next_expiry < 0 or expiry < self.next_expiry:
                self.next_expiry = expiry

    def enable(self, i: int, on: bool, position: float) -> None:
        if bool(on) == self.enabled[i]:
            return  # nothing changes (an enabled drive is never faulted: _set_fault disables it)
        if on and self.fault[i] == FAULT_NONE and self.powered:
            # bumpless: demand = actual, integrator takes over the brake's holding effort
            sp = min(max(position, self.lo[i]), self.hi[i])
            self.sp[i] = sp
            self.vff[i] = 0.0
            self.vff_dt[i] = 0.0
            self.sp_term[i] = self.kp[i] * sp
            self.target[i] = sp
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

    def set_power(self, on: bool, positions: Sequence[float]) -> None:
        """E-stop: cut power (fault every drive, brakes engage) or restore it."""
        self.powered = on
        if not on:
            for i in self.driven_index:
                self._set_fault(i, DriveFault.ESTOP, float(positions[i]))
        self._update_active()

    def _set_fault(self, i: int, code: DriveFault, position: float | None = None) -> None:
        if self.active[i] or self.enabled[i]:
            self.brake_pos[i] = self.position(i) if position is None else position
        if self.fault[i] == FAULT_NONE:
            self.fault[i] = int(code)
        self.enabled[i] = False
        self._update_active()

    def _update_active(self) -> None:
        powered = self.powered
        self.active = [
            (on and code == FAULT_NONE and powered) or not driven
            for on, code, driven in zip(self.enabled, self.fault, self.driven, strict=True)
        ]
        self.all_active = all(self.active)

    # --- hot path -------------------------------------------------------------------------
    def update(self, q: list[float], qd: list[float]) -> list[float]:
        """Sense the new joint state, then return the effort to apply at each joint for the next
        step (drive output minus Coulomb friction; 0 at joints without a drive). ``q`` and
        ``qd`` are the true state: the loop sees only its encoder, the brakes and the friction
        see the truth."""
        self.steps += 1
        steps = self.steps
        if self.next_expiry >= 0:  # extrapolate the demands with their feed-forward
            sp, vff_dt, vff, lo, hi, kp = self.sp, self.vff_dt, self.vff, self.lo, self.hi, self.kp
            for i in self.driven_index:
                x = min(max(sp[i] + vff_dt[i], lo[i]), hi[i])
                sp[i] = x
                self.sp_term[i] = kp[i] * x + vff[i]
            if steps >= self.next_expiry:
                self._expire()
        if self.moving:
            self._ramp()
        out = [0.0] * self.n
        loop_cpu, counts, vel_per_count = self.loop_cpu, self.counts, self.vel_per_count
        sp_term, kp_per_count, vmax, nvmax = (
            self.sp_term, self.kp_per_count, self.vmax, self.nvmax
        )  # fmt: skip
        kv, integ, umax, numax, kiv_dt = self.kv, self.integ, self.umax, self.numax, self.kiv_dt
        vel_meas, v_raw, u_raw, effort = self.vel_meas, self.v_raw, self.u_raw, self.effort
        inv_veps, coulomb, active = self.inv_veps, self.coulomb, self.active
        all_active = self.all_active
        windup = not steps & 15  # integrator clamped to the effort limit (anti-windup)
        for i in self.driven_index:
            # encoder: counts, velocity from the count difference
            cnt = float(math.floor(q[i] * loop_cpu[i]))
            vm = (cnt - counts[i]) * vel_per_count[i]
            vel_meas[i] = vm
            counts[i] = cnt
            # cascade: position P (+ feed-forward) -> velocity limit -> velocity PI -> limit
            v = sp_term[i] - kp_per_count[i] * cnt
            v_raw[i] = v
            v = min(max(v, nvmax[i]), vmax[i]) - vm
            u = kv[i] * v + integ[i]
            u_raw[i] = u
            u = min(max(u, numax[i]), umax[i])
            acc = integ[i] + v * kiv_dt[i]
            if windup:
                acc = min(max(acc, numax[i]), umax[i])
            if not all_active and not active[i]:  # brake; a disabled drive forgets its integral
                bmax = self.brake_max[i]
                brake = self.kb[i] * (self.brake_pos[i] - q[i]) - self.cb[i] * qd[i]
                u = min(max(brake, -bmax), bmax)
                acc = 0.0
            integ[i] = acc
            effort[i] = u
            out[i] = u - math.tanh(qd[i] * inv_veps[i]) * coulomb[i]
        return out

    def _ramp(self) -> None:
        """Advance the profiled axes' demand towards their targets (off the common path)."""
        for i in list(self.moving):
            if not self.active[i]:
                continue
            step = self.profile_step[i]
            d = min(max(self.target[i] - self.sp[i], -step), step)
            self.sp[i] += d
            self.profile_sat[i] = abs(d) >= step
            self.vff[i] = d / self.dt
            if self.sp[i] == self.target[i]:
                self.moving.discard(i)
                self.vff[i] = 0.0
                self.profile_sat[i] = False
            self.sp_term[i] = self.kp[i] * self.sp[i] + self.vff[i]

    def _expire(self) -> None:
        steps = self.steps
        pending = -1
        for i in range(self.n):
            e = self.expiry[i]
            if e <= steps:
                self.vff_dt[i] = 0.0
                self.vff[i] = 0.0
            elif self.vff_dt[i] != 0.0 and (pending < 0 or e < pending):
                pending = e
            self.sp_term[i] = self.kp[i] * self.sp[i] + self.vff[i]
        self.next_expiry = pending

    def sense(self, q: Sequence[float]) -> None:
        """Set the encoder to the state ``q`` (at power-up)."""
        self.counts = [float(math.floor(x * c)) for x, c in zip(q, self.loop_cpu, strict=True)]
        self.vel_meas = [0.0] * self.n

    # --- readings ---------------------------------------------------------------------------
    def status(self, i: int) -> DriveStatus:
        return STATUS_OF_BITS[self.status_bits(i)]

    def status_bits(self, i: int) -> int:
        """:meth:`status` as an int."""
        if self.active[i]:
            bits = 0
            if abs(self.u_raw[i]) > self.umax[i]:
                bits = _TORQUE_LIMIT
            if abs(self.v_raw[i]) > self.vmax[i] or self.profile_sat[i]:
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
        return self.counts[i] * self.inv_loop_cpu[i]

    def read_counts(self, i: int, q: float) -> int:
        return math.floor(q * self.read_cpu[i])

    def reported_effort(self, i: int) -> float:
        e = self.effort[i]
        div = self._effort_div[i]
        return e if div is None else e / div

    def reading(self, i: int, q: float) -> tuple[float, float, float, int, int, int]:
        """Everything drive ``i`` reports with its joint at ``q``, in one call: position,
        velocity, effort, counts (as :meth:`read_counts`), status bits, fault code."""
        cpu = self.read_cpu[i]
        counts = math.floor(q * cpu)
        e = self.effort[i]
        div = self._effort_div[i]
        return (
            counts / cpu,
            self.vel_meas[i],
            e if div is None else e / div,
            counts,
            self.status_bits(i),
            self.fault[i],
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

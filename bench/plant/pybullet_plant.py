"""The PyBullet plant: the reference machine with the patient, stepped at a fixed rate.

:class:`PybulletPlant` is the composition: its numbers come from the device
(:mod:`bench.plant.params`), its bodies from the layout (:mod:`bench.plant.world`), its steps from
the torque loop (:mod:`bench.plant.stepping`) and its truth from the physics
(:mod:`bench.plant.truth`); what the drives and sensors report is here. Bullet's joint motors are
off: every moving joint receives one torque per step, the sum of its drive (bench.plant.drives),
its friction, the belt, the end stops and the patient's joint damping.
"""

from __future__ import annotations

import contextlib
import logging
import math
import tempfile
from pathlib import Path
from types import TracebackType
from typing import Any

import numpy as np

from bench.device import load_device
from bench.device.model import PATIENT_MODELS, Device
from bench.errors import PlantError
from bench.plant import api
from bench.plant._pybullet import pb
from bench.plant.api import AxisReading, DriveFault, ForceReading
from bench.plant.drives import (
    FAULT_OF_CODE,
    LIMIT_SWITCH_BIT,
    STATUS_OF_BITS,
    DriveBank,
    Stepper,
)
from bench.plant.linktree import SIDES, Layout, build_layout
from bench.plant.params import AXIS_JOINTS, SOLVER_ITERATIONS, bodies, plant_params
from bench.plant.person import Rhythm
from bench.plant.stepping import TorqueLoop, linear_rows, read_states
from bench.plant.truth import ArmTruth, GroundTruth, arm_truth, chain_frame
from bench.plant.world import World, build_world, connect, write_urdfs

log = logging.getLogger(__name__)


class PybulletPlant:
    """The simulated trainer behind the :class:`bench.plant.api.Plant` interface.

    ``device`` is a loaded :class:`~bench.device.model.Device` (default: the reference machine and
    patient); the plant's patient is always ``device.patient`` (the true patient, which may
    differ from what the bench tells the firmware). ``patient_model`` is "rigid" (the chain the
    firmware is told about) or "realistic" (shoulder rhythm, grip and joint compliance:
    bench.plant.person); default: the patient file's ``model`` key, itself "rigid" by default.
    ``noise`` adds seeded Gaussian noise to the handle force sensors. Drives power up
    disabled with their brakes holding; :meth:`enable` them. :meth:`ground_truth` is the
    simulator's truth, for checks only.
    """

    def __init__(
        self,
        device: Device | None = None,
        *,
        dt_s: float = 1e-3,
        gui: bool = False,
        seed: int | None = None,
        noise: bool = False,
        solver_iterations: int = SOLVER_ITERATIONS,
        patient_model: str | None = None,
    ) -> None:
        if not (math.isfinite(dt_s) and 0.0 < dt_s <= 0.01):
            raise PlantError(f"dt_s {dt_s!r} outside (0, 0.01] s")
        self.device = device if device is not None else load_device()
        model = self.device.patient.model if patient_model is None else patient_model
        if model not in PATIENT_MODELS:
            raise PlantError(
                f"unknown patient model {model!r} (models: {', '.join(PATIENT_MODELS)})"
            )
        #: "rigid" (the chain the firmware is told about) or "realistic" (bench.plant.person);
        #: the patient itself is always the device's, whatever the HMI tells the firmware
        self.patient_model: str = model
        self.dt_s = float(dt_s)
        self._gui = gui
        self._seed = seed
        self._noise = noise
        self._iterations = int(solver_iterations)
        self.layout: Layout = build_layout(self.device, model)
        self._tmp = tempfile.TemporaryDirectory(prefix="bench-plant-")
        self._urdf_paths: list[Path] = write_urdfs(
            self.layout, self.device, Path(self._tmp.name), bodies(model)
        )
        self._client = -1
        self._closed = False
        self._client = connect(gui)
        try:
            self._setup_static()
            self._build()
        except BaseException:
            self.close()
            raise

    # --- construction ---------------------------------------------------------------------
    def _setup_static(self) -> None:
        """Parameters that do not change on reset: drive banks, stops, couplings."""
        pp = plant_params(self.device, self.layout, self.dt_s, self.patient_model)
        self._params = pp
        self._order = pp.joint_order
        real = self.device.patient.realistic
        self._rhythm: Rhythm | None = None
        if pp.person is not None and real is not None:
            self._rhythm = Rhythm.of(real.shoulder_girdle)
        self._n = pp.n
        self._jpos = pp.jpos
        self._bank = DriveBank(pp.drives, self.dt_s)
        self._stepper = Stepper(pp.stepper, self.dt_s)
        self._belt = pp.belt
        self._belt_rows = pp.belt_rows
        self._c0 = pp.c0
        self._rows = linear_rows(pp.a, pp.b)
        self._phi = pp.phi
        self._axis_at = pp.axis_at
        self._switch_keys = pp.switch_keys
        self._side_at = pp.side_at
        self._tail = pp.tail
        self._rng = np.random.default_rng(self._seed)
        self._f_range, self._f_res, self._f_noise = (
            pp.force_range_N,
            pp.force_resolution_N,
            pp.force_noise_N,
        )
        self._t_range, self._t_res = pp.torque_range_Nm, pp.torque_resolution_Nm
        self._grip_weight = pp.grip_weight_N
        self._disturbance_limit = pp.disturbance_limit

    def _build(self) -> None:
        c = self._client
        pp = self._params
        self._world: World = build_world(
            c,
            self._urdf_paths,
            self.layout,
            self.device,
            self.dt_s,
            self._iterations,
            self._order,
            self._rhythm,
        )
        hand = "hand" if self._rhythm is not None else "grip"  # where the patient's pull acts
        # state
        self._time = 0.0
        self._steps = 0
        self._estop = False
        self._disturb = np.zeros(self._n)
        self._base = self._c0.copy()
        self._loop = TorqueLoop(
            c,
            self._world.blocks,
            self._bank,
            self._stepper,
            self._rows,
            [float(x) for x in self._base],
            self._tail,
            pp.joint_stops,
            pp.shoulder_stops,
            {s: self._world.links[f"{s}_{hand}"] for s in SIDES},
            pp.person,
        )
        # readings of the current physics step: a reading is a function of the state, which only
        # step, reset, set_estop and the axis's own command/enable/reset_fault change
        self._readings: dict[str, AxisReading] = {}
        self._read_state()
        self._bank.reset_state(list(self._q))
        self._stepper.reset_state(float(self._q[self._tail]))
        self._rng = np.random.default_rng(self._seed)

    # --- the hot path -----------------------------------------------------------------------
    def _read_state(self) -> None:
        st = read_states(self._client, self._world.blocks)
        self._states = st
        self._q: list[float] = [float(y[0]) for y in st]
        self._qd: list[float] = [float(y[1]) for y in st]

    def step(self, n: int = 1) -> None:
        """Advance the simulation by ``n`` fixed steps."""
        self._check_open()
        self._readings.clear()
        self._q, self._qd, self._states = self._loop.run(n, self._q, self._qd, self._states)
        self._steps += n
        self._time = self._steps * self.dt_s

    # --- the Plant interface ----------------------------------------------------------------
    @property
    def time_s(self) -> float:
        return self._time

    def _axis(self, axis: str) -> str:
        if axis not in AXIS_JOINTS:
            raise PlantError(f"unknown axis '{axis}' (axes: {', '.join(api.ALL_AXES)})")
        return AXIS_JOINTS[axis]

    def _at(self, axis: str) -> tuple[int, float, float]:
        """Joint index and limit-switch thresholds of ``axis``; PlantError if unknown."""
        at = self._axis_at.get(axis)
        if at is None:
            self._axis(axis)  # raises with the list of axes (or TypeError, as a dict would)
            raise AssertionError(axis)  # pragma: no cover
        return at

    def command(self, axis: str, position: Any, velocity: Any = 0.0) -> None:
        # Any, not float: a caller's bad value must reach the checks below, not a type check
        i = self._at(axis)[0]
        try:
            pos, vel = float(position), float(velocity)
        except (TypeError, ValueError):
            pos, vel = math.nan, math.nan
        self._readings.pop(axis, None)
        if axis == "tail.bend":
            self._stepper.command(pos, vel)
        else:
            self._bank.command(i, pos, vel)

    def enable(self, axis: str, on: bool = True) -> None:
        i = self._at(axis)[0]
        self._readings.pop(axis, None)
        if axis == "tail.bend":
            self._stepper.enable(on)
        else:
            self._bank.enable(i, on, float(self._q[i]))

    def enable_all(self, on: bool = True) -> None:
        """Enable (or disable) every drive; a convenience for tests and scripts."""
        for axis in api.ALL_AXES:
            self.enable(axis, on)

    def reset_fault(self, axis: str) -> None:
        i = self._at(axis)[0]
        self._readings.pop(axis, None)
        if axis == "tail.bend":
            self._stepper.reset_fault()
        else:
            self._bank.reset_fault(i)

    def fault(self, axis: str) -> DriveFault:
        i = self._at(axis)[0]
        if axis == "tail.bend":
            return self._stepper.fault
        return FAULT_OF_CODE[int(self._bank.fault[i])]

    def read(self, axis: str) -> AxisReading:
        r = self._readings.get(axis)
        if r is None:
            r = self._readings[axis] = self._read(axis)
        return r

    def _read(self, axis: str) -> AxisReading:
        i, sw_lo, sw_hi = self._at(axis)
        q = float(self._q[i])
        switch = LIMIT_SWITCH_BIT if q <= sw_lo or q >= sw_hi else 0
        if axis == "tail.bend":
            s = self._stepper
            return AxisReading(
                position=s.count * s.load_rad_per_ustep,
                velocity=s.rate * s.load_rad_per_ustep,
                effort=s.torque,
                counts=s.count,
                status=STATUS_OF_BITS[s.status_bits() | switch],
                fault_code=s.fault,
            )
        pos, vel, effort, counts, bits, fault = self._bank.reading(i, q)
        return AxisReading(
            pos, vel, effort, counts, STATUS_OF_BITS[bits | switch], FAULT_OF_CODE[fault]
        )

    def force(self, side: str) -> ForceReading:
        if side not in SIDES:
            raise PlantError(f"unknown side '{side}' (sides: {', '.join(SIDES)})")
        i, k = self._side_at[side]
        fx, fz = self._grip_reaction(i)
        # the patient's pull = minus the mechanism's force on grip + hand, tared for the grip
        px, pz = -fx, -fz + self._grip_weight
        torque = -float(self._bank.effort[k])
        if self._noise:
            px += float(self._rng.normal(0.0, self._f_noise))
            pz += float(self._rng.normal(0.0, self._f_noise))
        return ForceReading(
            fx_N=_quantise(px, self._f_res, self._f_range),
            fz_N=_quantise(pz, self._f_res, self._f_range),
            torque_Nm=_quantise(torque, self._t_res, self._t_range),
        )

    def _grip_reaction(self, i: int) -> tuple[float, float]:
        """Force of the Z carriage on the grip (+hand) in M, from the grip joint's reaction."""
        j = self._phi[i]
        r = self._states[j][2]
        ph = float(self._q[j])
        cph, sph = math.cos(ph), math.sin(ph)
        # the reaction is in the grip frame, turned by phi about +Y
        return cph * r[0] + sph * r[2], -sph * r[0] + cph * r[2]

    def limit_switches(self) -> dict[str, bool]:
        out: dict[str, bool] = {}
        q = self._q
        for k_min, k_max, i, lo, hi in self._switch_keys:
            out[k_min] = q[i] <= lo
            out[k_max] = q[i] >= hi
        return out

    def set_estop(self, pressed: bool) -> None:
        pressed = bool(pressed)
        if pressed == self._estop:
            return
        self._estop = pressed
        self._readings.clear()
        log.info("e-stop %s", "pressed" if pressed else "released")
        self._bank.set_power(not pressed, list(self._q))
        self._stepper.set_power(not pressed)

    @property
    def estop_pressed(self) -> bool:
        return self._estop

    def reset(self) -> None:
        """Back to the power-up state: same model, home pose, drives disabled, time zero."""
        self._check_open()
        self._build()

    def close(self) -> None:
        if self._closed:
            return
        self._closed = True
        if self._client >= 0:
            with contextlib.suppress(pb.error):  # already gone
                pb.disconnect(physicsClientId=self._client)
        self._tmp.cleanup()

    def __enter__(self) -> PybulletPlant:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()

    def _check_open(self) -> None:
        if self._closed:
            raise PlantError("the plant is closed")

    # --- simulation-only access -------------------------------------------------------------
    def set_disturbance(self, joint_or_axis: str, effort: Any) -> None:
        """Simulation only: a constant external effort (N or N m) on a joint, e.g. a load on the
        tail stage; 0 removes it. Non-finite values are ignored, huge ones bounded."""
        joint = AXIS_JOINTS.get(joint_or_axis, joint_or_axis)
        if joint not in self._jpos:
            raise PlantError(
                f"unknown joint or axis '{joint_or_axis}' (joints: {', '.join(self._order)})"
            )
        e = float(effort)
        bound = self._disturbance_limit  # keeps the physics sane
        e = min(max(e, -bound), bound) if math.isfinite(e) else 0.0
        self._disturb[self._jpos[joint]] = e
        self._base = self._c0 + self._disturb
        self._loop.base = [float(x) for x in self._base]

    def set_patient_effort(self, side: str, fx_N: Any, fz_N: Any) -> None:
        """Simulation only: the patient pulls the grip with (fx, fz) N in the machine frame (the
        handle's force sensor reads it); (0, 0) stops. Non-finite values are ignored, huge ones
        bounded like :meth:`set_disturbance`."""
        if side not in SIDES:
            raise PlantError(f"unknown side '{side}' (sides: {', '.join(SIDES)})")
        bound = self._disturbance_limit
        fx, fz = (min(max(float(v), -bound), bound) if math.isfinite(v) else 0.0
                  for v in (fx_N, fz_N))  # fmt: skip
        efforts = self._loop.efforts
        if fx == 0.0 and fz == 0.0:
            efforts.pop(side, None)
        else:
            efforts[side] = (fx, fz)
        self._loop.effort_on = bool(efforts)

    def ground_truth(self) -> GroundTruth:
        """The simulator's truth (not a sensor reading): for checks and reports only."""
        self._check_open()
        c = self._client
        frame = chain_frame(c, self._world)
        pp = self._params
        arms: dict[str, ArmTruth] = {
            s: arm_truth(
                c,
                self._world,
                self.layout,
                frame,
                s,
                self._grip_reaction(i),
                self._q,
                pp.jpos,
                pp.arm_ranges[s],
                self._rhythm is not None,
            )
            for i, s in enumerate(SIDES)
        }
        stp = self._stepper
        rotor = float(self._q[self._tail]) * stp.p.gear_ratio
        cmd = stp.commanded_rotor()
        full_step = 2.0 * math.pi / stp.p.steps_per_rev
        return GroundTruth(
            time_s=self._time,
            arms=arms,
            joint_positions={j: float(self._q[i]) for i, j in enumerate(self._order)},
            joint_velocities={j: float(self._qd[i]) for i, j in enumerate(self._order)},
            chain_origin_m=frame.origin,
            tail_bend_rad=float(self._q[self._tail]),
            stepper_rotor_rad=rotor - stp.zero_rotor,
            stepper_commanded_rad=cmd - stp.zero_rotor,
            stepper_slip_steps=(cmd - rotor) / full_step,
            support_force_N=float(self._bank.effort[self._jpos["support_height"]]),
            knee_belt_force_N={s_: self._belt_force(i) for i, s_ in enumerate(SIDES)},
        )

    def _belt_force(self, i: int) -> float:
        bk, bc, r, home_pad, home_h = self._belt_rows
        k, h = self._belt[i]
        q, qd = self._q, self._qd
        return float(bk * (home_pad + r * (q[h] - home_h) - q[k]) + bc * (r * qd[h] - qd[k]))

    @property
    def steps(self) -> int:
        """Physics steps since the last reset."""
        return self._steps

    def __repr__(self) -> str:
        d = self.device
        return (
            f"PybulletPlant({d.name!r}, patient={d.patient.name!r}, "
            f"patient_model={self.patient_model!r}, dt_s={self.dt_s})"
        )


def _quantise(value: float, resolution: float, limit: float) -> float:
    v = min(max(value, -limit), limit)
    return round(v / resolution) * resolution

"""The PyBullet plant: the reference machine with the patient, stepped at a fixed rate.

Two multibodies hold the machine and the patient: the bed with the setup axes, trunk, tail stage
and knee pads, and the two handle mechanisms with the arms hanging from the grips (URDFs generated
from the device description into a temporary directory; a constraint spanning fewer links makes a
step cheaper). The arm loops are closed at the shoulders by point-to-point constraints.
Bullet's joint motors are off: every moving joint receives one torque per step, the sum of its
drive (bench.plant.drives), its friction, the belt, the end stops and the patient's joint
damping. The end stops are stiff spring-dampers computed here, not Bullet joint limits (see
bench.plant.urdf.render).
"""

from __future__ import annotations

import contextlib
import logging
import math
import os
import sys
import tempfile
from collections.abc import Iterator
from pathlib import Path
from types import TracebackType
from typing import Any

import numpy as np
import pybullet as pb

from bench.device import load_device
from bench.device.model import Device
from bench.errors import PlantError
from bench.plant import api
from bench.plant.api import AxisReading, DriveFault, ForceReading
from bench.plant.drives import (
    FAULT_OF_CODE,
    LIMIT_SWITCH_BIT,
    STATUS_OF_BITS,
    DriveBank,
    DriveParams,
    Stepper,
    StepperParams,
)
from bench.plant.layout import (
    GRAVITY_M_S2,
    SIDES,
    Layout,
    build_layout,
    drive_ratio,
    reflected_inertia,
    servo_effort_limit,
    servo_speed_limit,
    split_layout,
)
from bench.plant.truth import ArmTruth, GroundTruth
from bench.plant.urdf import render

log = logging.getLogger(__name__)

# axis name -> joint name
AXIS_JOINTS = {
    **{f"{s}.{a}": f"{s}_{a}" for s in SIDES for a in api.HANDLE_AXES},
    "tail.bend": "tail_bend",
    "setup.bed_lift": "bed_lift",
    "setup.support_height": "support_height",
    "setup.support_fore_aft": "support_fore_aft",
}
POSITION_AXES = api.SERVO_AXES + api.SETUP_AXES  # the axes of the DriveBank
PASSIVE_JOINTS = tuple(f"{s}_{j}" for s in SIDES for j in ("wrist", "elbow"))
KNEE_JOINTS = tuple(f"{s}_knee_pad" for s in SIDES)
# the joint vector handed to Bullet, one block per multibody
MACHINE_JOINTS = ("bed_lift", "support_fore_aft", "support_height", "tail_bend") + KNEE_JOINTS
HANDLE_JOINTS = tuple(AXIS_JOINTS[a] for a in api.SERVO_AXES) + PASSIVE_JOINTS
JOINT_ORDER = MACHINE_JOINTS + HANDLE_JOINTS
BODIES = (("machine", ("bed_lift",)), ("handles", tuple(f"{s}_handle_x" for s in SIDES)))

SERVO_BANDWIDTH_RAD_S = 2 * math.pi * 50.0  # velocity loop of the handle servos
# linear setup actuators: a stiff screw drive that ramps to each target at its maximum speed
SETUP_BANDWIDTH_RAD_S = 2 * math.pi * 50.0
SETUP_LOOP_SPEED_FACTOR = 5.0  # loop velocity limit (no-load speed) / ramp speed
SETUP_LOOP_COUNTS_PER_M = 1e7  # the setup actuators' internal motor encoder
SETUP_FRICTION_FRACTION = 0.02  # Coulomb friction of a setup actuator, of its force limit
STOP_OMEGA_DT = 0.05  # end-stop natural frequency x dt (stiff, yet stable with explicit torques)
BELT_OMEGA_DT = 0.1  # knee-pad belt stiffness, same measure
SWITCH_BAND_M = 0.002  # a limit switch is made this close to the end of travel
SWITCH_BAND_RAD = 0.005
SOLVER_ITERATIONS = 20
DISTURBANCE_LIMIT = 10.0  # a disturbance is at most this many times the largest drive effort
# patient's shoulder range (planar-chain angle q1); the shoulder is a ball joint, so its stop and
# damping are applied as the equivalent torques on the grip, wrist and elbow joints
_SHOULDER_MAP = (1.0, -1.0, -1.0)  # d(q1)/d(phi, wrist, elbow)


class PybulletPlant:
    """The simulated trainer behind the :class:`bench.plant.api.Plant` interface.

    ``device`` is a loaded :class:`~bench.device.model.Device` (default: the reference machine and
    patient). ``noise`` adds seeded Gaussian noise to the handle force sensors. Drives power up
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
    ) -> None:
        if not (math.isfinite(dt_s) and 0.0 < dt_s <= 0.01):
            raise PlantError(f"dt_s {dt_s!r} outside (0, 0.01] s")
        self.device = device if device is not None else load_device()
        self.dt_s = float(dt_s)
        self._gui = gui
        self._seed = seed
        self._noise = noise
        self._iterations = int(solver_iterations)
        self.layout: Layout = build_layout(self.device)
        self._tmp = tempfile.TemporaryDirectory(prefix="bench-plant-")
        self._urdf_paths: list[Path] = []
        for name, first in BODIES:
            path = Path(self._tmp.name) / f"{name}.urdf"
            sub = split_layout(self.layout, first, f"{self.layout.name}-{name}")
            path.write_text(render(sub, self.device.name, stops_in_bullet=False), encoding="utf-8")
            self._urdf_paths.append(path)
        self._client = -1
        self._closed = False
        self._client = pb.connect(pb.GUI if gui else pb.DIRECT)
        if self._client < 0:
            raise PlantError("could not connect to the PyBullet physics server")
        if gui:
            pb.configureDebugVisualizer(pb.COV_ENABLE_GUI, 0, physicsClientId=self._client)
            pb.resetDebugVisualizerCamera(
                2.6, 45.0, -30.0, [1.0, 0.0, 0.6], physicsClientId=self._client
            )
        try:
            self._setup_static()
            self._build()
        except BaseException:
            self.close()
            raise

    # --- construction ---------------------------------------------------------------------
    def _setup_static(self) -> None:
        """Parameters that do not change on reset: drive banks, stops, couplings."""
        dev, lay, dt = self.device, self.layout, self.dt_s
        m = dev.machine
        self._n = len(JOINT_ORDER)
        self._jpos = {name: i for i, name in enumerate(JOINT_ORDER)}
        joint_axis = {AXIS_JOINTS[a]: a for a in POSITION_AXES}
        params: list[DriveParams] = []
        for jname in JOINT_ORDER:
            if jname not in joint_axis:
                params.append(DriveParams.idle(jname))
                continue
            axis = joint_axis[jname]
            joint = lay.joint(jname)
            inertia = _driven_inertia(lay, joint.name)
            if axis.startswith("setup."):
                sa = getattr(m.setup_axes, axis.split(".", 1)[1])
                params.append(
                    DriveParams(
                        axis,
                        1.0,
                        sa.max_force_N,
                        SETUP_LOOP_SPEED_FACTOR * sa.max_speed_m_s,
                        SETUP_LOOP_COUNTS_PER_M,
                        1.0 / sa.resolution_m,
                        SETUP_FRICTION_FRACTION * sa.max_force_N,
                        0.0,
                        inertia,
                        joint.lower,
                        joint.upper,
                        SETUP_BANDWIDTH_RAD_S,
                        sa.max_force_N,
                        False,
                        profile_speed=sa.max_speed_m_s,
                    )
                )
            else:
                drv = getattr(m.drives, axis.split(".", 1)[1])
                r = drive_ratio(drv)
                params.append(
                    DriveParams(
                        axis,
                        r,
                        servo_effort_limit(drv),
                        servo_speed_limit(drv),
                        drv.encoder_counts_per_rev * r / (2 * math.pi),
                        drv.encoder_counts_per_rev * r / (2 * math.pi),
                        drv.coulomb_friction_Nm * r,
                        drv.viscous_friction_Nms * r * r,
                        inertia,
                        joint.lower,
                        joint.upper,
                        SERVO_BANDWIDTH_RAD_S,
                        drv.rated_torque_Nm * r,
                        True,
                    )
                )
        self._bank = DriveBank(params, dt)
        tail = lay.joint("tail_bend")
        st = m.stepper
        self._stepper = Stepper(
            StepperParams(
                st.steps_per_rev,
                st.microsteps,
                st.max_step_rate_hz,
                st.max_accel_hz_s,
                st.pull_out_torque_Nm,
                st.holding_torque_Nm,
                m.tail.gear_ratio,
                _driven_inertia(lay, "tail_bend", through_passive=True),
                tail.lower,
                tail.upper,
            ),
            dt,
        )
        # end stops on every joint (patient joints: the patient's limits)
        lo = np.array([lay.joint(j).lower for j in JOINT_ORDER])
        hi = np.array([lay.joint(j).upper for j in JOINT_ORDER])
        inert = np.array([_driven_inertia(lay, j, through_passive=True) for j in JOINT_ORDER])
        w = STOP_OMEGA_DT / dt
        # Everything linear in the state goes into tau = c0 + A q + B qd: the drives' viscous
        # friction, the knee-pad belts and the patient's shoulder damping.
        n = self._n
        a_mat, b_mat, c0 = np.zeros((n, n)), np.zeros((n, n)), np.zeros(n)
        b_mat -= np.diag(self._bank.viscous)
        # knee-pad belts: pad <- handle X of the coupled side; the belt force f on the pad is
        # f = bk (home_pad + r (x_h - home_h) - x_pad) + bc (r v_h - v_pad), and -r f on the handle
        kp = m.knee_pad
        r = kp.belt_ratio
        pad_mass = _driven_inertia(lay, KNEE_JOINTS[0], through_passive=True)
        wb = BELT_OMEGA_DT / dt
        bk, bc = pad_mass * wb * wb, 2.0 * 0.7 * pad_mass * wb
        self._belt: list[tuple[int, int]] = []
        for s in SIDES:
            h = self._jpos[_coupled_handle(s, kp.coupling)]
            k = self._jpos[f"{s}_knee_pad"]
            self._belt.append((k, h))
            row_q, row_v = np.zeros(n), np.zeros(n)
            row_q[h], row_q[k] = bk * r, -bk
            row_v[h], row_v[k] = bc * r, -bc
            f0 = bk * (kp.home_x_m - r * kp.handle_home_x_m)
            a_mat[k] += row_q
            b_mat[k] += row_v
            c0[k] += f0
            a_mat[h] -= r * row_q
            b_mat[h] -= r * row_v
            c0[h] -= r * f0
        self._belt_rows = (bk, bc, r, kp.home_x_m, kp.handle_home_x_m)
        # shoulders: q1 = phi - wrist - elbow (planar chain); damping -d q1' as joint torques
        p = dev.patient
        sh_map = np.zeros((2, n))
        for i, s in enumerate(SIDES):
            for jn, g in zip(("handle_phi", "wrist", "elbow"), _SHOULDER_MAP, strict=True):
                sh_map[i, self._jpos[f"{s}_{jn}"]] = g
        b_mat -= p.joint_damping_Nms_per_rad.shoulder * sh_map.T @ sh_map
        # end stops on every joint and both shoulders (s = row . q): past an end by pen, the
        # stop pushes back with k pen - c s' along the row
        sh = p.joint_limits_rad.shoulder
        sh_inert = _driven_inertia(lay, f"{SIDES[0]}_elbow", through_passive=True)
        inert = np.concatenate([inert, [sh_inert, sh_inert]])
        k_stop, c_stop = inert * w * w, 2.0 * inert * w
        self._joint_stops: list[tuple[int, float, float, float, float]] = [
            (j, float(lo[j]), float(hi[j]), float(k_stop[j]), float(c_stop[j])) for j in range(n)
        ]
        self._shoulder_stops: list[tuple[list[tuple[int, float]], float, float, float, float]] = [
            (
                [(int(col), float(sh_map[i, col])) for col in np.flatnonzero(sh_map[i])],
                float(sh.min),
                float(sh.max),
                float(k_stop[n + i]),
                float(c_stop[n + i]),
            )
            for i in range(len(SIDES))
        ]
        self._a, self._b, self._c0 = a_mat, b_mat, c0
        # constant efforts: the Z carriages carry their rotor's reflected mass as a URDF mass,
        # whose weight is not real; cancel it
        for s in SIDES:
            c0[self._jpos[f"{s}_handle_z"]] += reflected_inertia(m.drives.handle_z) * GRAVITY_M_S2
        self._phi = [self._jpos[f"{s}_handle_phi"] for s in SIDES]
        # per axis: joint index and the limit switches' thresholds (made at q <= lo or q >= hi)
        self._axis_at: dict[str, tuple[int, float, float]] = {}
        for axis in api.ALL_AXES:
            j = lay.joint(AXIS_JOINTS[axis])
            band = SWITCH_BAND_RAD if j.type == "revolute" else SWITCH_BAND_M
            self._axis_at[axis] = (self._jpos[j.name], j.lower + band, j.upper - band)
        self._switch_keys = [(f"{a}.min", f"{a}.max", *self._axis_at[a]) for a in api.ALL_AXES]
        self._side_at = {s: (i, self._jpos[f"{s}_handle_phi"]) for i, s in enumerate(SIDES)}
        self._tail = self._jpos["tail_bend"]
        self._rng = np.random.default_rng(self._seed)
        sens = m.sensors
        self._f_range, self._f_res, self._f_noise = (
            sens.handle_force_range_N,
            sens.handle_force_resolution_N,
            sens.handle_force_noise_N,
        )
        self._t_range, self._t_res = sens.handle_torque_range_Nm, sens.handle_torque_resolution_Nm
        self._grip_weight = m.handle.grip_mass_kg * GRAVITY_M_S2
        self._disturbance_limit = DISTURBANCE_LIMIT * max(
            max(self._bank.umax), st.holding_torque_Nm * m.tail.gear_ratio
        )

    def _build(self) -> None:
        c = self._client
        pb.resetSimulation(physicsClientId=c)
        pb.setGravity(0.0, 0.0, -GRAVITY_M_S2, physicsClientId=c)
        pb.setPhysicsEngineParameter(
            fixedTimeStep=self.dt_s,
            numSolverIterations=self._iterations,
            numSubSteps=0,
            deterministicOverlappingPairs=1,
            physicsClientId=c,
        )
        flags = pb.URDF_USE_INERTIA_FROM_FILE | pb.URDF_MERGE_FIXED_LINKS
        self._bodies: list[int] = []
        self._links: dict[str, tuple[int, int]] = {}
        joint_at: dict[str, tuple[int, int]] = {}
        for path in self._urdf_paths:
            with _quiet_stdout():  # the URDF importer narrates every merged link on stdout
                body = pb.loadURDF(str(path), useFixedBase=True, flags=flags, physicsClientId=c)
            if body < 0:
                raise PlantError(f"{path}: PyBullet could not load the URDF")
            self._bodies.append(body)
            nj = pb.getNumJoints(body, physicsClientId=c)
            for i in range(nj):
                info = pb.getJointInfo(body, i, physicsClientId=c)
                joint_at[info[1].decode()] = (body, i)
                self._links[info[12].decode()] = (body, i)
            pb.setJointMotorControlArray(
                body, list(range(nj)), pb.VELOCITY_CONTROL, forces=[0.0] * nj, physicsClientId=c
            )
        missing = [j for j in JOINT_ORDER if j not in joint_at]
        if missing:
            raise PlantError(f"joints missing after loading the URDFs: {', '.join(missing)}")
        self._blocks = []
        start = 0
        for body in self._bodies:
            idx = [joint_at[j][1] for j in JOINT_ORDER if joint_at[j][0] == body]
            self._blocks.append((body, idx, start, start + len(idx)))
            start += len(idx)
        for s in SIDES:
            body, j = joint_at[f"{s}_handle_phi"]
            pb.enableJointForceTorqueSensor(body, j, True, physicsClientId=c)
        home = self._home_positions(joint_at)
        for name, val in home.items():
            body, j = joint_at[name]
            pb.resetJointState(body, j, val, 0.0, physicsClientId=c)
        self._constraints: dict[str, int] = {}
        trunk = self._links["abdominal_support"]  # the trunk is merged into the support
        trunk_off = self.layout.joint("trunk_rest").xyz
        for s in SIDES:
            ua = self._links[f"{s}_upper_arm"]
            in_trunk = tuple(
                a + b for a, b in zip(trunk_off, self.layout.shoulder_in_trunk[s], strict=True)
            )
            cid = pb.createConstraint(
                trunk[0],
                trunk[1],
                ua[0],
                ua[1],
                pb.JOINT_POINT2POINT,
                [0.0, 0.0, 0.0],
                self._in_com(trunk, in_trunk),
                self._in_com(ua, self.layout.shoulder_in_upper_arm[s]),
                physicsClientId=c,
            )
            self._constraints[s] = cid
        self._trunk_off = trunk_off
        # state
        self._time = 0.0
        self._steps = 0
        self._estop = False
        self._disturb = np.zeros(self._n)
        self._effort: dict[str, tuple[float, float]] = {}
        self._effort_on = False
        self._base = self._c0.copy()
        self._linear_rows()
        # readings of the current physics step: a reading is a function of the state, which only
        # step, reset, set_estop and the axis's own command/enable/reset_fault change
        self._readings: dict[str, AxisReading] = {}
        self._read_state()
        self._bank.reset_state(list(self._q))
        self._stepper.reset_state(float(self._q[self._tail]))
        self._rng = np.random.default_rng(self._seed)

    def _link_state(self, link: str) -> Any:
        body, i = self._links[link]
        return pb.getLinkState(body, i, computeForwardKinematics=True, physicsClientId=self._client)

    def _in_com(self, link: tuple[int, int], point: tuple[float, ...]) -> list[float]:
        """A point given in a link's URDF frame, expressed in its inertial (COM) frame."""
        dyn = pb.getDynamicsInfo(link[0], link[1], physicsClientId=self._client)
        inv_p, inv_o = pb.invertTransform(dyn[3], dyn[4])
        pos, _ = pb.multiplyTransforms(inv_p, inv_o, point, (0.0, 0.0, 0.0, 1.0))
        return list(pos)

    def _home_positions(self, joint_at: dict[str, tuple[int, int]]) -> dict[str, float]:
        """Setup axes at their defaults, each arm at the trajectory's centre pose.

        The grip pose that puts the shoulder on the trunk is found with Bullet's own forward
        kinematics (arm joints set, then the handle shifted), not with bench.kinematics.
        """
        c = self._client
        m = self.device.machine
        q = self.device.trajectory.offsets_rad
        home: dict[str, float] = {
            "bed_lift": m.bed.lift_default_m,
            "support_height": m.abdominal_support.height_default_m,
            "support_fore_aft": m.abdominal_support.fore_aft_default_m,
            "tail_bend": 0.0,
        }
        hx, hz = m.handle.travel_x_m.centre, m.handle.travel_z_m.centre
        for s in SIDES:
            home[f"{s}_handle_phi"] = q[0] + q[1] + q[2]
            home[f"{s}_wrist"] = q[2]
            home[f"{s}_elbow"] = q[1]
            home[f"{s}_handle_x"] = hx
            home[f"{s}_handle_z"] = hz
        for name, val in home.items():
            pb.resetJointState(*joint_at[name], val, 0.0, physicsClientId=c)
        trunk = self._link_state("abdominal_support")
        off = self.layout.joint("trunk_rest").xyz
        for s in SIDES:
            ua = self._link_state(f"{s}_upper_arm")
            sh = pb.multiplyTransforms(
                ua[4], ua[5], self.layout.shoulder_in_upper_arm[s], (0, 0, 0, 1)
            )[0]
            pt = tuple(a + b for a, b in zip(off, self.layout.shoulder_in_trunk[s], strict=True))
            target = pb.multiplyTransforms(trunk[4], trunk[5], pt, (0, 0, 0, 1))[0]
            home[f"{s}_handle_x"] = hx + target[0] - sh[0]
            home[f"{s}_handle_z"] = hz + target[2] - sh[2]
            for ax in ("handle_x", "handle_z"):
                j = self.layout.joint(f"{s}_{ax}")
                if not j.lower <= home[j.name] <= j.upper:
                    raise PlantError(
                        f"{s}.{ax}: home position {home[j.name]:.4f} outside "
                        f"[{j.lower:g}, {j.upper:g}] for patient {self.device.patient.name}"
                    )
        kp = m.knee_pad
        for s in SIDES:
            h = _coupled_handle(s, kp.coupling)
            home[f"{s}_knee_pad"] = kp.home_x_m + kp.belt_ratio * (home[h] - kp.handle_home_x_m)
        return home

    # --- the hot path -----------------------------------------------------------------------
    def _read_state(self) -> None:
        st: tuple[Any, ...] = ()
        for body, idx, _, _ in self._blocks:
            st += tuple(pb.getJointStates(body, idx, physicsClientId=self._client))
        self._states = st
        self._q: list[float] = [float(y[0]) for y in st]
        self._qd: list[float] = [float(y[1]) for y in st]

    def _linear_rows(self) -> None:
        """The sparse rows of tau = c0 + A q + B qd (+ disturbances) for the hot path."""
        a, b = self._a, self._b
        self._rows: list[tuple[list[tuple[int, float]], list[tuple[int, float]]]] = [
            (
                [(int(c), float(a[j, c])) for c in np.flatnonzero(a[j])],
                [(int(c), float(b[j, c])) for c in np.flatnonzero(b[j])],
            )
            for j in range(self._n)
        ]
        self._base_list = [float(x) for x in self._base]

    def step(self, n: int = 1) -> None:
        """Advance the simulation by ``n`` fixed steps."""
        self._check_open()
        self._readings.clear()
        c = self._client
        torque_mode = pb.TORQUE_CONTROL
        set_torques, step_sim, get_states = (
            pb.setJointMotorControlArray,
            pb.stepSimulation,
            pb.getJointStates,
        )
        update, step_ctrl = self._bank.update, self._stepper.control
        (b0, idx0, _, n0), (b1, idx1, _, _) = self._blocks
        rows, base, tail = self._rows, self._base_list, self._tail
        stops, shoulder_stops = self._joint_stops, self._shoulder_stops
        q, qd, st = self._q, self._qd, self._states
        for _ in range(n):
            tau: list[float] = update(q, qd)
            # everything linear in the state: viscous friction, belts, shoulder damping, efforts
            for j, (row_q, row_v) in enumerate(rows):
                t = base[j]
                for col, g in row_q:
                    t += g * q[col]
                for col, g in row_v:
                    t += g * qd[col]
                tau[j] += t
            # end stops: a stiff spring-damper past either end (joints, then the shoulders)
            for j, lo, hi, k, cs in stops:
                x = q[j]
                if x < lo:
                    tau[j] += k * (lo - x) - cs * qd[j]
                elif x > hi:
                    tau[j] += k * (hi - x) - cs * qd[j]
            for cols, lo, hi, k, cs in shoulder_stops:
                x = 0.0
                v = 0.0
                for col, g in cols:
                    x += g * q[col]
                    v += g * qd[col]
                pen = lo - x if x < lo else (hi - x if x > hi else 0.0)
                if pen != 0.0:
                    f = k * pen - cs * v
                    for col, g in cols:
                        tau[col] += g * f
            js = st[tail]
            tau[tail] += step_ctrl(js[0], js[1])
            set_torques(b0, idx0, torque_mode, forces=tau[:n0], physicsClientId=c)
            set_torques(b1, idx1, torque_mode, forces=tau[n0:], physicsClientId=c)
            if self._effort_on:
                self._apply_effort()
            step_sim(physicsClientId=c)
            st = get_states(b0, idx0, physicsClientId=c) + get_states(b1, idx1, physicsClientId=c)
            q = [float(y[0]) for y in st]
            qd = [float(y[1]) for y in st]
        self._q, self._qd, self._states = q, qd, st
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
                f"unknown joint or axis '{joint_or_axis}' (joints: {', '.join(JOINT_ORDER)})"
            )
        e = float(effort)
        bound = self._disturbance_limit  # keeps the physics sane
        e = min(max(e, -bound), bound) if math.isfinite(e) else 0.0
        self._disturb[self._jpos[joint]] = e
        self._base = self._c0 + self._disturb
        self._base_list = [float(x) for x in self._base]

    def set_patient_effort(self, side: str, fx_N: Any, fz_N: Any) -> None:
        """Simulation only: the patient pulls the grip with (fx, fz) N in the machine frame (the
        handle's force sensor reads it); (0, 0) stops. Non-finite values are ignored, huge ones
        bounded like :meth:`set_disturbance`."""
        if side not in SIDES:
            raise PlantError(f"unknown side '{side}' (sides: {', '.join(SIDES)})")
        bound = self._disturbance_limit
        fx, fz = (min(max(float(v), -bound), bound) if math.isfinite(v) else 0.0
                  for v in (fx_N, fz_N))  # fmt: skip
        if fx == 0.0 and fz == 0.0:
            self._effort.pop(side, None)
        else:
            self._effort[side] = (fx, fz)
        self._effort_on = bool(self._effort)

    def _apply_effort(self) -> None:
        c = self._client
        for side, (fx, fz) in self._effort.items():
            body, link = self._links[f"{side}_grip"]
            pos = pb.getLinkState(body, link, physicsClientId=c)[0]
            pb.applyExternalForce(body, link, (fx, 0.0, fz), pos, pb.WORLD_FRAME, physicsClientId=c)

    def ground_truth(self) -> GroundTruth:
        """The simulator's truth (not a sensor reading): for checks and reports only."""
        self._check_open()
        c = self._client
        sup = self._link_state("abdominal_support")
        origin, trunk_o = pb.multiplyTransforms(sup[4], sup[5], self._trunk_off, (0, 0, 0, 1))
        inv_p, inv_o = pb.invertTransform(origin, trunk_o)
        arms: dict[str, ArmTruth] = {}
        for i, s in enumerate(SIDES):
            names = (f"{s}_upper_arm", f"{s}_forearm", f"{s}_grip")
            states = [self._link_state(n) for n in names]
            angles: list[float] = []
            oop = 0.0
            for k, ls in enumerate(states):
                _, o = pb.multiplyTransforms(inv_p, inv_o, ls[4], ls[5])
                m = pb.getMatrixFromQuaternion(o)
                dx, dy, dz = m[0], m[3], m[6]  # the link's x axis in P-aligned trunk axes
                angles.append(math.atan2(-dz, dx))
                if k == 0:
                    oop = math.asin(max(-1.0, min(1.0, dy)))
            a_ua, a_fa, a_gr = angles
            q1 = _wrap(a_ua, -0.5 * math.pi)
            q2 = _wrap(a_fa - a_ua, -math.pi)
            q3 = _wrap(a_gr - a_fa, -math.pi)
            phi = _wrap(a_gr, -math.pi / 6.0)
            gpos, _ = pb.multiplyTransforms(inv_p, inv_o, states[2][4], states[2][5])
            ua = states[0]
            sh_ua = pb.multiplyTransforms(
                ua[4], ua[5], self.layout.shoulder_in_upper_arm[s], (0, 0, 0, 1)
            )[0]
            pt = tuple(
                a + b
                for a, b in zip(self._trunk_off, self.layout.shoulder_in_trunk[s], strict=True)
            )
            sh_tr = pb.multiplyTransforms(sup[4], sup[5], pt, (0, 0, 0, 1))[0]
            gap = math.dist(sh_ua, sh_tr)
            cf = pb.getConstraintState(self._constraints[s], physicsClientId=c)
            arms[s] = ArmTruth(
                q_rad=(q1, q2, q3),
                shoulder_out_of_plane_rad=oop,
                shoulder_gap_m=gap,
                handle_pose=(gpos[0], -gpos[2], phi),
                shoulder_force_N=(float(cf[0]), float(cf[1]), float(cf[2])),
                grip_reaction_N=self._grip_reaction(i),
            )
        stp = self._stepper
        rotor = float(self._q[self._tail]) * stp.p.gear_ratio
        cmd = stp.commanded_rotor()
        full_step = 2.0 * math.pi / stp.p.steps_per_rev
        return GroundTruth(
            time_s=self._time,
            arms=arms,
            joint_positions={j: float(self._q[i]) for i, j in enumerate(JOINT_ORDER)},
            joint_velocities={j: float(self._qd[i]) for i, j in enumerate(JOINT_ORDER)},
            chain_origin_m=(origin[0], origin[1], origin[2]),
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
        return f"PybulletPlant({d.name!r}, patient={d.patient.name!r}, dt_s={self.dt_s})"


def _coupled_handle(side: str, coupling: str) -> str:
    """The handle X joint whose belt drives ``side``'s knee pad."""
    if coupling == "contralateral":
        return f"{'right' if side == 'left' else 'left'}_handle_x"
    return f"{side}_handle_x"


@contextlib.contextmanager
def _quiet_stdout() -> Iterator[None]:
    """Silence what C code writes to file descriptor 1 (pybullet's loaders print there)."""
    fd = 1  # the process's stdout, whatever sys.stdout has been replaced with
    with contextlib.suppress(Exception):
        sys.stdout.flush()
    try:
        saved = os.dup(fd)
    except OSError:
        yield  # no stdout at all: nothing to silence
        return
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), fd)
            yield
    finally:
        os.dup2(saved, fd)
        os.close(saved)


def _wrap(angle: float, lower: float) -> float:
    """``angle`` moved by whole turns into [lower, lower + 2 pi)."""
    return (angle - lower) % (2.0 * math.pi) + lower


def _quantise(value: float, resolution: float, limit: float) -> float:
    v = min(max(value, -limit), limit)
    return round(v / resolution) * resolution


def _driven_inertia(layout: Layout, joint_name: str, through_passive: bool = False) -> float:
    """Mass (prismatic) or inertia about the axis (revolute) of the links a joint moves, in the
    zero configuration; by default not through the patient's passive joints (what a drive moves
    rigidly)."""
    joint = layout.joint(joint_name)
    children: dict[str, list[Any]] = {}
    for j in layout.joints:
        children.setdefault(j.parent, []).append(j)
    # link origins in the zero configuration (all joint rpy are zero)
    origin: dict[str, np.ndarray] = {layout.links[0].name: np.zeros(3)}
    for j in layout.joints:
        origin[j.child] = origin[j.parent] + np.array(j.xyz)
    axis = np.array(joint.axis)
    pivot = origin[joint.child]
    total = 0.0
    todo = [joint.child]
    while todo:
        name = todo.pop()
        lk = layout.link(name)
        if lk.inertial is not None:
            it = lk.inertial
            if joint.type == "prismatic":
                total += it.mass
            else:
                r = origin[name] + np.array(it.com) - pivot
                d2 = float(r @ r - (r @ axis) ** 2)
                i_axis = float(axis @ np.diag([it.ixx, it.iyy, it.izz]) @ axis)
                total += i_axis + it.mass * d2
        for j in children.get(name, []):
            if through_passive or j.effort > 0.0 or j.type == "fixed":
                todo.append(j.child)
    return total

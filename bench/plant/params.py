"""The plant's numbers: pure functions of the device, its patient and the time step.

Everything here is computed once per plant and does not change on reset: the joint vector handed
to Bullet, the drive and stepper parameters, the end stops, the knee-pad belts, the patient's
shoulder damping and stop (the linear terms ``tau = c0 + A q + B qd``), the limit-switch
thresholds and the sensor ranges. :class:`~bench.plant.pybullet_plant.PybulletPlant` composes
them with the PyBullet world (:mod:`bench.plant.world`) and the stepping loop
(:mod:`bench.plant.stepping`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from bench.device.model import Device, PassiveMoment
from bench.plant import api
from bench.plant.drives import DriveParams, StepperParams
from bench.plant.linktree import (
    GRAVITY_M_S2,
    SIDES,
    Layout,
    drive_ratio,
    reflected_inertia,
    servo_effort_limit,
    servo_speed_limit,
)
from bench.plant.person import GIRDLE_AXES, SHIFT_AXES, ArmTerms, PersonLoop, RangeModel, Rhythm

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
JOINT_ORDER = MACHINE_JOINTS + HANDLE_JOINTS  # the rigid patient's (see joint_order)
GIRDLE_JOINTS = tuple(f"{s}_{a}" for s in SIDES for a in GIRDLE_AXES)
SHIFT_JOINTS = tuple(f"{s}_{a}" for s in SIDES for a in SHIFT_AXES)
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
SHOULDER_MAP = (1.0, -1.0, -1.0)  # d(q1)/d(phi, wrist, elbow)

#: a stop: joint index, lower and upper end, stiffness and damping
JointStop = tuple[int, float, float, float, float]
#: a stop on a combination of joints (the shoulder's q1): (joint, gain) pairs, ends, k, c
CombinedStop = tuple[list[tuple[int, float]], float, float, float, float]


@dataclass(frozen=True)
class PlantParams:
    """What :func:`plant_params` derives from the device for one time step."""

    patient_model: str  # "rigid" or "realistic" (bench.plant.person)
    joint_order: tuple[str, ...]  # the joint vector handed to Bullet (joint_order())
    n: int
    jpos: dict[str, int]  # joint name -> index in joint_order
    drives: list[DriveParams]  # one per joint (idle entries for joints without a drive)
    stepper: StepperParams
    # tau = c0 + A q + B qd: viscous friction, knee-pad belts, shoulder damping, Z-carriage tare
    a: np.ndarray
    b: np.ndarray
    c0: np.ndarray
    belt: list[tuple[int, int]]  # per side: (knee pad, coupled handle X) joint indices
    belt_rows: tuple[float, float, float, float, float]  # stiffness, damping, ratio, homes
    joint_stops: list[JointStop]
    shoulder_stops: list[CombinedStop]
    phi: list[int]  # per side: the grip joint
    axis_at: dict[str, tuple[int, float, float]]  # axis -> joint, switch thresholds
    switch_keys: list[tuple[str, str, int, float, float]]
    side_at: dict[str, tuple[int, int]]  # side -> (side index, grip joint)
    tail: int
    force_range_N: float
    force_resolution_N: float
    force_noise_N: float
    torque_range_Nm: float
    torque_resolution_Nm: float
    grip_weight_N: float
    disturbance_limit: float
    # per side: the (shoulder, elbow, wrist) joints' elastic range model, for the truth (rigid:
    # the stiff stop's spring; realistic: the passive moment)
    arm_ranges: dict[str, tuple[RangeModel, RangeModel, RangeModel]]
    person: PersonLoop | None  # the realistic patient's per-step terms


def joint_order(patient_model: str = "rigid") -> tuple[str, ...]:
    """The joint vector handed to Bullet, body by body (see :func:`bodies`): the machine, then
    the handles. The realistic patient adds the girdle's slides to the machine and the hand's
    slides to each handle, which is then a body of its own."""
    if patient_model == "realistic":
        arms = tuple(
            j
            for s in SIDES
            for j in (
                *(AXIS_JOINTS[f"{s}.{a}"] for a in api.HANDLE_AXES),
                f"{s}_wrist",
                f"{s}_elbow",
                *(f"{s}_{a}" for a in SHIFT_AXES),
            )
        )
        return MACHINE_JOINTS + GIRDLE_JOINTS + arms
    return JOINT_ORDER


def bodies(patient_model: str = "rigid") -> tuple[tuple[str, tuple[str, ...]], ...]:
    """The multibodies (name, first joints) the plant splits its layout into. A constraint that
    spans fewer degrees of freedom makes a step cheaper: the realistic patient's bigger arms
    each get a body of their own."""
    if patient_model == "realistic":
        return (BODIES[0], *((f"{s}_handle", (f"{s}_handle_x",)) for s in SIDES))
    return BODIES


def drive_params(
    device: Device, layout: Layout, order: tuple[str, ...] = JOINT_ORDER
) -> list[DriveParams]:
    """One :class:`DriveParams` per joint of ``order`` (idle where no drive)."""
    m = device.machine
    joint_axis = {AXIS_JOINTS[a]: a for a in POSITION_AXES}
    params: list[DriveParams] = []
    for jname in order:
        if jname not in joint_axis:
            params.append(DriveParams.idle(jname))
            continue
        axis = joint_axis[jname]
        joint = layout.joint(jname)
        inertia = driven_inertia(layout, joint.name)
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
    return params


def stepper_params(device: Device, layout: Layout) -> StepperParams:
    """The tail-bend stepper with the stage's inertia at the load."""
    m = device.machine
    tail = layout.joint("tail_bend")
    st = m.stepper
    return StepperParams(
        st.steps_per_rev,
        st.microsteps,
        st.max_step_rate_hz,
        st.max_accel_hz_s,
        st.pull_out_torque_Nm,
        st.holding_torque_Nm,
        m.tail.gear_ratio,
        driven_inertia(layout, "tail_bend", through_passive=True),
        tail.lower,
        tail.upper,
    )


def plant_params(
    device: Device, layout: Layout, dt: float, patient_model: str = "rigid"
) -> PlantParams:
    """Everything the plant derives from ``device`` and ``layout`` (built for the same
    ``patient_model``) for time step ``dt`` (s)."""
    dev, lay = device, layout
    m = dev.machine
    order = joint_order(patient_model)
    n = len(order)
    jpos = {name: i for i, name in enumerate(order)}
    drives = drive_params(dev, lay, order)
    stepper = stepper_params(dev, lay)
    st = m.stepper
    # end stops on every joint (patient joints: the patient's limits)
    lo = np.array([lay.joint(j).lower for j in order])
    hi = np.array([lay.joint(j).upper for j in order])
    inert = np.array([driven_inertia(lay, j, through_passive=True) for j in order])
    w = STOP_OMEGA_DT / dt
    # Everything linear in the state goes into tau = c0 + A q + B qd: the drives' viscous
    # friction, the knee-pad belts and the patient's shoulder damping.
    a_mat, b_mat, c0 = np.zeros((n, n)), np.zeros((n, n)), np.zeros(n)
    b_mat -= np.diag([float(p.viscous) for p in drives])
    # knee-pad belts: pad <- handle X of the coupled side; the belt force f on the pad is
    # f = bk (home_pad + r (x_h - home_h) - x_pad) + bc (r v_h - v_pad), and -r f on the handle
    kp = m.knee_pad
    r = kp.belt_ratio
    pad_mass = driven_inertia(lay, KNEE_JOINTS[0], through_passive=True)
    wb = BELT_OMEGA_DT / dt
    bk, bc = pad_mass * wb * wb, 2.0 * 0.7 * pad_mass * wb
    belt: list[tuple[int, int]] = []
    for s in SIDES:
        h = jpos[coupled_handle(s, kp.coupling)]
        k = jpos[f"{s}_knee_pad"]
        belt.append((k, h))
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
    # shoulders: q1 = phi - wrist - elbow (planar chain); damping -d q1' as joint torques
    p = dev.patient
    sh_map = shoulder_map(jpos)
    b_mat -= p.joint_damping_Nms_per_rad.shoulder * sh_map.T @ sh_map
    # end stops on every joint and both shoulders (s = row . q): past an end by pen, the
    # stop pushes back with k pen - c s' along the row
    sh = p.joint_limits_rad.shoulder
    sh_inert = driven_inertia(lay, f"{SIDES[0]}_elbow", through_passive=True)
    inert = np.concatenate([inert, [sh_inert, sh_inert]])
    k_stop, c_stop = inert * w * w, 2.0 * inert * w
    joint_stops: list[JointStop] = [
        (j, float(lo[j]), float(hi[j]), float(k_stop[j]), float(c_stop[j])) for j in range(n)
    ]
    shoulder_stops: list[CombinedStop] = [
        (
            [(int(col), float(sh_map[i, col])) for col in np.flatnonzero(sh_map[i])],
            float(sh.min),
            float(sh.max),
            float(k_stop[n + i]),
            float(c_stop[n + i]),
        )
        for i in range(len(SIDES))
    ]
    arm_ranges = _rigid_ranges(dev, jpos, joint_stops, shoulder_stops)
    person: PersonLoop | None = None
    if patient_model == "realistic":
        person, arm_ranges = _realistic(dev, jpos, joint_stops, shoulder_stops, a_mat, b_mat)
        # the patient's joints: the passive moments instead of the stops; the slides: springs
        own = set(PASSIVE_JOINTS + GIRDLE_JOINTS + SHIFT_JOINTS)
        joint_stops = [js for js in joint_stops if order[js[0]] not in own]
        shoulder_stops = []
    # constant efforts: the Z carriages carry their rotor's reflected mass as a URDF mass,
    # whose weight is not real; cancel it
    for s in SIDES:
        c0[jpos[f"{s}_handle_z"]] += reflected_inertia(m.drives.handle_z) * GRAVITY_M_S2
    # per axis: joint index and the limit switches' thresholds (made at q <= lo or q >= hi)
    axis_at: dict[str, tuple[int, float, float]] = {}
    for axis in api.ALL_AXES:
        j = lay.joint(AXIS_JOINTS[axis])
        band = SWITCH_BAND_RAD if j.type == "revolute" else SWITCH_BAND_M
        axis_at[axis] = (jpos[j.name], j.lower + band, j.upper - band)
    sens = m.sensors
    return PlantParams(
        patient_model=patient_model,
        joint_order=order,
        n=n,
        jpos=jpos,
        drives=drives,
        stepper=stepper,
        a=a_mat,
        b=b_mat,
        c0=c0,
        belt=belt,
        belt_rows=(bk, bc, r, kp.home_x_m, kp.handle_home_x_m),
        joint_stops=joint_stops,
        shoulder_stops=shoulder_stops,
        phi=[jpos[f"{s}_handle_phi"] for s in SIDES],
        axis_at=axis_at,
        switch_keys=[(f"{a}.min", f"{a}.max", *axis_at[a]) for a in api.ALL_AXES],
        side_at={s: (i, jpos[f"{s}_handle_phi"]) for i, s in enumerate(SIDES)},
        tail=jpos["tail_bend"],
        force_range_N=sens.handle_force_range_N,
        force_resolution_N=sens.handle_force_resolution_N,
        force_noise_N=sens.handle_force_noise_N,
        torque_range_Nm=sens.handle_torque_range_Nm,
        torque_resolution_Nm=sens.handle_torque_resolution_Nm,
        grip_weight_N=m.handle.grip_mass_kg * GRAVITY_M_S2,
        disturbance_limit=DISTURBANCE_LIMIT
        * max(max(float(p.effort_limit) for p in drives), st.holding_torque_Nm * m.tail.gear_ratio),
        arm_ranges=arm_ranges,
        person=person,
    )


def _rigid_ranges(
    dev: Device,
    jpos: dict[str, int],
    joint_stops: list[JointStop],
    shoulder_stops: list[CombinedStop],
) -> dict[str, tuple[RangeModel, RangeModel, RangeModel]]:
    """The rigid patient's stops as range models (no exponential: the stop's spring only)."""
    none = PassiveMoment(0.0, 1.0, 0.0, 1.0)
    out: dict[str, tuple[RangeModel, RangeModel, RangeModel]] = {}
    for i, s in enumerate(SIDES):
        sh = shoulder_stops[i]
        el = joint_stops[jpos[f"{s}_elbow"]]
        wr = joint_stops[jpos[f"{s}_wrist"]]
        out[s] = (
            RangeModel.of(none, sh[1], sh[2], sh[3], sh[4]),
            RangeModel.of(none, el[1], el[2], el[3], el[4]),
            RangeModel.of(none, wr[1], wr[2], wr[3], wr[4]),
        )
    return out


def _realistic(
    dev: Device,
    jpos: dict[str, int],
    joint_stops: list[JointStop],
    shoulder_stops: list[CombinedStop],
    a_mat: np.ndarray,
    b_mat: np.ndarray,
) -> tuple[PersonLoop, dict[str, tuple[RangeModel, RangeModel, RangeModel]]]:
    """The realistic patient's terms; adds the grip's linear springs to ``a_mat``/``b_mat``."""
    p = dev.patient
    real = p.realistic
    assert real is not None  # build_layout has checked
    pm = real.passive_moments
    lim = p.joint_limits_rad
    grip = real.grip
    arms: list[ArmTerms] = []
    ranges: dict[str, tuple[RangeModel, RangeModel, RangeModel]] = {}
    for i, s in enumerate(SIDES):
        # the passive moment never gets stiffer than the rigid stop (explicit-step stability)
        sh_k, sh_c = shoulder_stops[i][3], shoulder_stops[i][4]
        el = joint_stops[jpos[f"{s}_elbow"]]
        wr = joint_stops[jpos[f"{s}_wrist"]]
        r = (
            RangeModel.of(pm.shoulder, lim.shoulder.min, lim.shoulder.max, sh_k, sh_c),
            RangeModel.of(pm.elbow, lim.elbow.min, lim.elbow.max, el[3], el[4]),
            RangeModel.of(pm.wrist, lim.wrist.min, lim.wrist.max, wr[3], wr[4]),
        )
        ranges[s] = r
        arms.append(
            ArmTerms(
                jpos[f"{s}_handle_phi"],
                jpos[f"{s}_wrist"],
                jpos[f"{s}_elbow"],
                jpos[f"{s}_girdle_x"],
                jpos[f"{s}_girdle_z"],
                *r,
            )
        )
        for ax in SHIFT_AXES:
            j = jpos[f"{s}_{ax}"]
            a_mat[j, j] -= grip.stiffness_N_per_m
            b_mat[j, j] -= grip.damping_Ns_per_m
    g = real.shoulder_girdle
    loop = PersonLoop(arms, Rhythm.of(g), g.stiffness_N_per_m, g.damping_Ns_per_m)
    return loop, ranges


def shoulder_map(jpos: dict[str, int]) -> np.ndarray:
    """Rows (one per side) of d(q1)/d(joint vector): q1 = phi - wrist - elbow."""
    sh_map = np.zeros((len(SIDES), len(jpos)))
    for i, s in enumerate(SIDES):
        for jn, g in zip(("handle_phi", "wrist", "elbow"), SHOULDER_MAP, strict=True):
            sh_map[i, jpos[f"{s}_{jn}"]] = g
    return sh_map


def coupled_handle(side: str, coupling: str) -> str:
    """The handle X joint whose belt drives ``side``'s knee pad."""
    if coupling == "contralateral":
        return f"{'right' if side == 'left' else 'left'}_handle_x"
    return f"{side}_handle_x"


def driven_inertia(layout: Layout, joint_name: str, through_passive: bool = False) -> float:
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

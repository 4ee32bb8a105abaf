"""The simulator's ground truth: what no sensor of the real machine reports. For checks only.

:class:`GroundTruth` is a snapshot (``PybulletPlant.ground_truth``); the functions below measure
the arms from the physics (link orientations and the shoulder constraints), never from
bench.kinematics.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from bench.plant._pybullet import pb
from bench.plant.linktree import Layout
from bench.plant.person import RangeModel
from bench.plant.world import World, link_state


@dataclass(frozen=True)
class ArmTruth:
    """One arm, measured from the physics (link orientations), in the chain frame P."""

    q_rad: tuple[float, float, float]  # shoulder, elbow, wrist (bench.kinematics convention)
    shoulder_out_of_plane_rad: float  # upper-arm axis out of the handle plane
    shoulder_gap_m: float  # distance between the two halves of the shoulder ball joint
    handle_pose: tuple[float, float, float]  # [px, py, phi] of the grip in P
    shoulder_force_N: tuple[float, float, float]  # ball-joint constraint force (Bullet's frame)
    grip_reaction_N: tuple[float, float]  # mechanism force on the grip + hand, machine X and Z
    # The patient's joints against their anatomical range (patient joint_limits_deg), per joint
    # (shoulder, elbow, wrist): the elastic moment the joint's tissues exert (N m, + raises the
    # angle; rigid patient: the stiff end stop's spring) and how far the joint is past its range
    # (rad; - below, + above, 0 inside).
    passive_moment_Nm: tuple[float, float, float] = (0.0, 0.0, 0.0)
    range_excursion_rad: tuple[float, float, float] = (0.0, 0.0, 0.0)
    # The glenohumeral centre (the upper arm's shoulder point) less its nominal position (the
    # patient's abdomen_to_shoulder_m along P's x, in the handle plane): P x, P y and out of the
    # plane (M.Y), m. Rigid patient: the ball joint's gap only.
    glenohumeral_offset_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    # The hand's grip point less the grip's centre, P x and P y, m (rigid patient: 0).
    hand_on_grip_shift_m: tuple[float, float] = (0.0, 0.0)


@dataclass(frozen=True)
class GroundTruth:
    """A snapshot of the simulation (``PybulletPlant.ground_truth``)."""

    time_s: float
    arms: dict[str, ArmTruth]
    joint_positions: dict[str, float]  # every moving joint of the machine and the patient, SI
    joint_velocities: dict[str, float]
    chain_origin_m: tuple[float, float, float]  # P's origin (the support pivot) in M
    tail_bend_rad: float
    stepper_rotor_rad: float  # true rotor angle at the motor, from the power-up zero
    stepper_commanded_rad: float  # rotor angle the microstep count asks for
    stepper_slip_steps: float  # full steps the rotor is behind (+) or ahead (-) of the count
    support_force_N: float  # support-height actuator force (carries the trunk)
    knee_belt_force_N: dict[str, float]  # belt force on each knee pad carriage

    @property
    def left(self) -> ArmTruth:
        return self.arms["left"]

    @property
    def right(self) -> ArmTruth:
        return self.arms["right"]


@dataclass(frozen=True)
class ChainFrame:
    """The chain frame P in the world: its origin and orientation, their inverse, the support."""

    origin: tuple[float, float, float]
    inv_p: Any
    inv_o: Any
    support: Any  # Bullet's link state of the abdominal support (the trunk is merged into it)


def chain_frame(client: int, world: World) -> ChainFrame:
    """Where P is now: the trunk frame on the abdominal support."""
    sup = link_state(client, world.links, "abdominal_support")
    origin, trunk_o = pb.multiplyTransforms(sup[4], sup[5], world.trunk_off, (0, 0, 0, 1))
    inv_p, inv_o = pb.invertTransform(origin, trunk_o)
    return ChainFrame((origin[0], origin[1], origin[2]), inv_p, inv_o, sup)


def arm_truth(
    client: int,
    world: World,
    layout: Layout,
    frame: ChainFrame,
    side: str,
    grip_reaction_N: tuple[float, float],
    q: list[float],
    jpos: dict[str, int],
    ranges: tuple[RangeModel, RangeModel, RangeModel],
    realistic: bool = False,
) -> ArmTruth:
    """``side``'s arm measured from its links' orientations in P and its shoulder constraint;
    its joints against their ranges from the joint vector ``q`` (``jpos``: name -> index)."""
    s = side
    inv_p, inv_o, sup = frame.inv_p, frame.inv_o, frame.support
    names = (f"{s}_upper_arm", f"{s}_forearm", f"{s}_grip")
    states = [link_state(client, world.links, n) for n in names]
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
    q1 = wrap(a_ua, -0.5 * math.pi)
    q2 = wrap(a_fa - a_ua, -math.pi)
    q3 = wrap(a_gr - a_fa, -math.pi)
    phi = wrap(a_gr, -math.pi / 6.0)
    gpos, _ = pb.multiplyTransforms(inv_p, inv_o, states[2][4], states[2][5])
    ua = states[0]
    sh_ua = pb.multiplyTransforms(ua[4], ua[5], layout.shoulder_in_upper_arm[s], (0, 0, 0, 1))[0]
    pt = tuple(a + b for a, b in zip(world.trunk_off, layout.shoulder_in_trunk[s], strict=True))
    sh_nominal = pb.multiplyTransforms(sup[4], sup[5], pt, (0, 0, 0, 1))[0]
    sh_tr = sh_nominal
    shift: tuple[float, float] = (0.0, 0.0)
    if realistic:
        sh_tr = link_state(client, world.links, f"{s}_glenoid")[4]
        hand = link_state(client, world.links, f"{s}_hand")[4]
        hp, _ = pb.multiplyTransforms(inv_p, inv_o, hand, (0, 0, 0, 1))
        shift = (hp[0] - gpos[0], -(hp[2] - gpos[2]))
    gap = math.dist(sh_ua, sh_tr)
    cf = pb.getConstraintState(world.constraints[s], physicsClientId=client)
    gh, _ = pb.multiplyTransforms(inv_p, inv_o, sh_ua, (0, 0, 0, 1))
    nom, _ = pb.multiplyTransforms(inv_p, inv_o, sh_nominal, (0, 0, 0, 1))
    # joint-vector angles, as the joints' stops and passive moments see them
    qe, qw = q[jpos[f"{s}_elbow"]], q[jpos[f"{s}_wrist"]]
    qj = (q[jpos[f"{s}_handle_phi"]] - qw - qe, qe, qw)
    return ArmTruth(
        q_rad=(q1, q2, q3),
        shoulder_out_of_plane_rad=oop,
        shoulder_gap_m=gap,
        handle_pose=(gpos[0], -gpos[2], phi),
        shoulder_force_N=(float(cf[0]), float(cf[1]), float(cf[2])),
        grip_reaction_N=grip_reaction_N,
        passive_moment_Nm=(
            ranges[0].elastic(qj[0]),
            ranges[1].elastic(qj[1]),
            ranges[2].elastic(qj[2]),
        ),  # fmt: skip
        range_excursion_rad=(
            ranges[0].excursion(qj[0]),
            ranges[1].excursion(qj[1]),
            ranges[2].excursion(qj[2]),
        ),  # fmt: skip
        glenohumeral_offset_m=(gh[0] - nom[0], -(gh[2] - nom[2]), gh[1] - nom[1]),
        hand_on_grip_shift_m=shift,
    )


def wrap(angle: float, lower: float) -> float:
    """``angle`` moved by whole turns into [lower, lower + 2 pi)."""
    return (angle - lower) % (2.0 * math.pi) + lower

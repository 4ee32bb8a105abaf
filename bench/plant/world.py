"""The PyBullet world: URDFs written from the layout, loaded, posed at home, shoulders closed.

Two multibodies hold the machine and the patient: the bed with the setup axes, trunk, tail stage
and knee pads, and the two handle mechanisms with the arms hanging from the grips (a constraint
spanning fewer links makes a step cheaper). The arm loops are closed at the shoulders by
point-to-point constraints (DEVICE.md part C). Bullet's joint motors are switched off: the plant
applies every joint torque itself (bench.plant.stepping).
"""

from __future__ import annotations

import contextlib
import os
import sys
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from bench.device.model import Device
from bench.errors import PlantError
from bench.plant._pybullet import pb
from bench.plant.linktree import GRAVITY_M_S2, SIDES, Layout, split_layout
from bench.plant.params import BODIES, JOINT_ORDER, coupled_handle
from bench.plant.person import Rhythm
from bench.plant.urdf import render

#: a joint or link in the world: (body id, joint/link index)
Where = tuple[int, int]


@dataclass
class World:
    """What :func:`build_world` made: the bodies, where each link is, and the shoulder loops."""

    bodies: list[int]
    links: dict[str, Where]  # link name -> (body, link index)
    joint_at: dict[str, Where]  # joint name -> (body, joint index)
    # per body: (body id, its joints' indices in JOINT_ORDER order, first and end in JOINT_ORDER)
    blocks: list[tuple[int, list[int], int, int]]
    constraints: dict[str, int]  # side -> shoulder constraint id
    trunk_off: tuple[float, float, float]  # the trunk frame in the support link's frame


def write_urdfs(
    layout: Layout,
    device: Device,
    folder: Path,
    split: tuple[tuple[str, tuple[str, ...]], ...] = BODIES,
) -> list[Path]:
    """One URDF per multibody of ``split`` (name, first joints), written into ``folder``."""
    paths: list[Path] = []
    for name, first in split:
        path = folder / f"{name}.urdf"
        sub = split_layout(layout, first, f"{layout.name}-{name}")
        path.write_text(render(sub, device.name, stops_in_bullet=False), encoding="utf-8")
        paths.append(path)
    return paths


def connect(gui: bool) -> int:
    """A new physics client (DIRECT, or a GUI window with a view of the bed)."""
    client = int(pb.connect(pb.GUI if gui else pb.DIRECT))
    if client < 0:
        raise PlantError("could not connect to the PyBullet physics server")
    if gui:
        pb.configureDebugVisualizer(pb.COV_ENABLE_GUI, 0, physicsClientId=client)
        pb.resetDebugVisualizerCamera(2.6, 45.0, -30.0, [1.0, 0.0, 0.6], physicsClientId=client)
    return client


def build_world(
    client: int,
    urdf_paths: list[Path],
    layout: Layout,
    device: Device,
    dt_s: float,
    iterations: int,
    order: tuple[str, ...] = JOINT_ORDER,
    rhythm: Rhythm | None = None,
) -> World:
    """Reset the simulation and build the world anew, at the home pose, at rest.

    ``order`` is the plant's joint vector; with ``rhythm`` (the realistic patient) the shoulder
    constraints hold the girdle's glenoid point, set to the rhythm's position at home."""
    c = client
    pb.resetSimulation(physicsClientId=c)
    pb.setGravity(0.0, 0.0, -GRAVITY_M_S2, physicsClientId=c)
    pb.setPhysicsEngineParameter(
        fixedTimeStep=dt_s,
        numSolverIterations=iterations,
        numSubSteps=0,
        deterministicOverlappingPairs=1,
        physicsClientId=c,
    )
    flags = pb.URDF_USE_INERTIA_FROM_FILE | pb.URDF_MERGE_FIXED_LINKS
    bodies: list[int] = []
    links: dict[str, Where] = {}
    joint_at: dict[str, Where] = {}
    for path in urdf_paths:
        with quiet_stdout():  # the URDF importer narrates every merged link on stdout
            body = pb.loadURDF(str(path), useFixedBase=True, flags=flags, physicsClientId=c)
        if body < 0:
            raise PlantError(f"{path}: PyBullet could not load the URDF")
        bodies.append(body)
        nj = pb.getNumJoints(body, physicsClientId=c)
        for i in range(nj):
            info = pb.getJointInfo(body, i, physicsClientId=c)
            joint_at[info[1].decode()] = (body, i)
            links[info[12].decode()] = (body, i)
        pb.setJointMotorControlArray(
            body, list(range(nj)), pb.VELOCITY_CONTROL, forces=[0.0] * nj, physicsClientId=c
        )
    missing = [j for j in order if j not in joint_at]
    if missing:
        raise PlantError(f"joints missing after loading the URDFs: {', '.join(missing)}")
    blocks: list[tuple[int, list[int], int, int]] = []
    start = 0
    for body in bodies:
        idx = [joint_at[j][1] for j in order if joint_at[j][0] == body]
        blocks.append((body, idx, start, start + len(idx)))
        start += len(idx)
    for s in SIDES:
        body, j = joint_at[f"{s}_handle_phi"]
        pb.enableJointForceTorqueSensor(body, j, True, physicsClientId=c)
    home = home_positions(c, links, joint_at, layout, device, rhythm)
    for name, val in home.items():
        body, j = joint_at[name]
        pb.resetJointState(body, j, val, 0.0, physicsClientId=c)
    constraints: dict[str, int] = {}
    trunk = links["abdominal_support"]  # the trunk is merged into the support
    trunk_off = layout.joint("trunk_rest").xyz
    for s in SIDES:
        ua = links[f"{s}_upper_arm"]
        anchor = trunk
        in_trunk = tuple(a + b for a, b in zip(trunk_off, layout.shoulder_in_trunk[s], strict=True))
        if rhythm is not None:
            anchor, in_trunk = links[f"{s}_glenoid"], (0.0, 0.0, 0.0)
        cid = pb.createConstraint(
            anchor[0],
            anchor[1],
            ua[0],
            ua[1],
            pb.JOINT_POINT2POINT,
            [0.0, 0.0, 0.0],
            in_com(c, anchor, in_trunk),
            in_com(c, ua, layout.shoulder_in_upper_arm[s]),
            physicsClientId=c,
        )
        constraints[s] = cid
    return World(bodies, links, joint_at, blocks, constraints, trunk_off)


def link_state(client: int, links: dict[str, Where], link: str) -> Any:
    """Bullet's state of ``link`` (world position and orientation of its URDF frame at [4], [5])."""
    body, i = links[link]
    return pb.getLinkState(body, i, computeForwardKinematics=True, physicsClientId=client)


def in_com(client: int, link: Where, point: tuple[float, ...]) -> list[float]:
    """A point given in a link's URDF frame, expressed in its inertial (COM) frame."""
    dyn = pb.getDynamicsInfo(link[0], link[1], physicsClientId=client)
    inv_p, inv_o = pb.invertTransform(dyn[3], dyn[4])
    pos, _ = pb.multiplyTransforms(inv_p, inv_o, point, (0.0, 0.0, 0.0, 1.0))
    return list(pos)


def home_positions(
    client: int,
    links: dict[str, Where],
    joint_at: dict[str, Where],
    layout: Layout,
    device: Device,
    rhythm: Rhythm | None = None,
) -> dict[str, float]:
    """Setup axes at their defaults, each arm at the trajectory's centre pose.

    The grip pose that puts the shoulder on the trunk (realistic patient: on the glenoid point,
    at the rhythm's position for that pose) is found with Bullet's own forward kinematics (arm
    joints set, then the handle shifted), not with bench.kinematics.
    """
    c = client
    m = device.machine
    q = device.trajectory.offsets_rad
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
        if rhythm is not None:
            dx, dy = rhythm.offset(q[0])
            home[f"{s}_girdle_x"], home[f"{s}_girdle_z"] = dx, -dy  # M.Z = -P.y
            home[f"{s}_hand_shift_x"] = home[f"{s}_hand_shift_z"] = 0.0
    for name, val in home.items():
        pb.resetJointState(*joint_at[name], val, 0.0, physicsClientId=c)
    trunk = link_state(c, links, "abdominal_support")
    off = layout.joint("trunk_rest").xyz
    for s in SIDES:
        ua = link_state(c, links, f"{s}_upper_arm")
        sh = pb.multiplyTransforms(ua[4], ua[5], layout.shoulder_in_upper_arm[s], (0, 0, 0, 1))[0]
        pt = tuple(a + b for a, b in zip(off, layout.shoulder_in_trunk[s], strict=True))
        target = pb.multiplyTransforms(trunk[4], trunk[5], pt, (0, 0, 0, 1))[0]
        if rhythm is not None:
            target = link_state(c, links, f"{s}_glenoid")[4]
        home[f"{s}_handle_x"] = hx + target[0] - sh[0]
        home[f"{s}_handle_z"] = hz + target[2] - sh[2]
        for ax in ("handle_x", "handle_z"):
            j = layout.joint(f"{s}_{ax}")
            if not j.lower <= home[j.name] <= j.upper:
                raise PlantError(
                    f"{s}.{ax}: home position {home[j.name]:.4f} outside "
                    f"[{j.lower:g}, {j.upper:g}] for patient {device.patient.name}"
                )
    kp = m.knee_pad
    for s in SIDES:
        h = coupled_handle(s, kp.coupling)
        home[f"{s}_knee_pad"] = kp.home_x_m + kp.belt_ratio * (home[h] - kp.handle_home_x_m)
    return home


@contextlib.contextmanager
def quiet_stdout() -> Iterator[None]:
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

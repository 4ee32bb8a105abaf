"""The ruler agrees with the physics: for random handle poses, the patient's joint angles measured
in the simulation equal the closed-form IK of the handle pose, and FK of them gives the pose."""

from __future__ import annotations

import math

import numpy as np
from plant_helpers import SIDES, drive_poses, machine_setpoints

from bench.kinematics import fk, ik
from bench.plant.pybullet_plant import PybulletPlant

N_POSES = 200  # 100 per arm, both arms moving at once
ANGLE_TOL_DEG = 0.05
POSITION_TOL_M = 1e-3


def _in_workspace(plant: PybulletPlant, q: np.ndarray) -> bool:
    h = plant.device.machine.handle
    x, z, phi = machine_setpoints(plant.device, fk(plant.device.arm, q))
    margin = 0.005
    return (
        h.travel_x_m.min + margin <= x <= h.travel_x_m.max - margin
        and h.travel_z_m.min + margin <= z <= h.travel_z_m.max - margin
        and h.phi_rad.min <= phi <= h.phi_rad.max
    )


def _sample(plant: PybulletPlant, rng: np.random.Generator, n: int) -> list[np.ndarray]:
    """``n`` joint configurations uniform in the Table 1 ranges whose handle pose lies inside
    the handle travel, visited in nearest-neighbour order (short moves keep the test quick)."""
    arm = plant.device.arm
    pool: list[np.ndarray] = []
    while len(pool) < n:
        q = rng.uniform(arm.q_min, arm.q_max)
        if _in_workspace(plant, q):
            pool.append(q)
    centre = 0.5 * (arm.q_min + arm.q_max)
    out: list[np.ndarray] = []
    here = centre
    while pool:
        i = min(range(len(pool)), key=lambda j: float(np.abs(pool[j] - here).max()))
        here = pool.pop(i)
        out.append(here)
    return out


def test_measured_joint_angles_equal_ik_of_the_handle_pose(plant: PybulletPlant) -> None:
    arm = plant.device.arm
    rng = np.random.default_rng(20191466)
    per_side = N_POSES // 2
    goals = {s: _sample(plant, rng, per_side) for s in SIDES}
    current = {s: np.array(plant.ground_truth().arms[s].q_rad) for s in SIDES}
    worst_deg, worst_m, worst_gap, worst_oop = 0.0, 0.0, 0.0, 0.0
    for k in range(per_side):
        goal = {s: goals[s][k] for s in SIDES}
        drive_poses(plant, current, goal, lambda q: fk(arm, q), move_s=0.1, settle_s=0.15)
        truth = plant.ground_truth()
        for s in SIDES:
            pose = fk(arm, goal[s])
            expected = ik(arm, pose)
            assert bool(expected.ok), f"{s} pose {k}: {expected.reason}"
            measured = np.array(truth.arms[s].q_rad)
            err_deg = float(np.degrees(np.abs(measured - expected.q)).max())
            err_m = float(np.hypot(*(fk(arm, measured)[:2] - pose[:2])))
            worst_deg = max(worst_deg, err_deg)
            worst_m = max(worst_m, err_m)
            worst_gap = max(worst_gap, truth.arms[s].shoulder_gap_m)
            worst_oop = max(worst_oop, abs(truth.arms[s].shoulder_out_of_plane_rad))
            assert err_deg <= ANGLE_TOL_DEG, f"{s} pose {k}: {np.degrees(measured)} vs ik"
            assert err_m <= POSITION_TOL_M, f"{s} pose {k}: fk(measured) {err_m * 1e3:.3f} mm off"
        current = goal
    print(
        f"\nruler: {N_POSES} poses, max |q_physics - ik(pose)| = {worst_deg:.4f} deg, "
        f"max |fk(q_physics) - pose| = {worst_m * 1e3:.4f} mm, shoulder gap max "
        f"{worst_gap * 1e6:.2f} um, out of plane max {math.degrees(worst_oop):.2e} deg"
    )

"""The handle servos follow the eq. 4 crawl under the patient's load."""

from __future__ import annotations

import math

import numpy as np
from plant_helpers import SIDES, drive_poses, machine_setpoints

from bench.kinematics import crawl, fk
from bench.plant.api import DriveStatus
from bench.plant.pybullet_plant import PybulletPlant

TRACKING_TOL_DEG = 0.5


def test_servo_axes_follow_the_eq4_crawl_within_half_a_degree(plant: PybulletPlant) -> None:
    dev, dt = plant.device, plant.dt_s
    arm, spec = dev.arm, dev.trajectory
    t = np.arange(0.0, 12.0, dt)  # one period of the elbow and wrist waves, half of the shoulder
    q, qd, _ = crawl(arm, spec, t)
    poses = fk(arm, q)
    sp = np.array([machine_setpoints(dev, p) for p in poses])
    vel = np.gradient(sp, dt, axis=0)
    # start where the crawl starts: ramp there first
    home = {s: np.array(plant.ground_truth().arms[s].q_rad) for s in SIDES}
    drive_poses(plant, home, {s: q[0] for s in SIDES}, lambda x: fk(arm, x), 0.5, 0.3)
    err_phi_deg = 0.0
    err_xz_mm = 0.0
    err_q_deg = 0.0
    max_effort = 0.0
    flags = DriveStatus.OK
    for i in range(t.size):
        for s in SIDES:
            plant.command(f"{s}.handle_x", sp[i, 0], vel[i, 0])
            plant.command(f"{s}.handle_z", sp[i, 1], vel[i, 1])
            plant.command(f"{s}.handle_phi", sp[i, 2], vel[i, 2])
        plant.step()
        if i % 10 == 0:
            truth = plant.ground_truth()
            for s in SIDES:
                jp = truth.joint_positions
                err_phi_deg = max(err_phi_deg, math.degrees(abs(jp[f"{s}_handle_phi"] - sp[i, 2])))
                err_xz_mm = max(
                    err_xz_mm,
                    1e3 * abs(jp[f"{s}_handle_x"] - sp[i, 0]),
                    1e3 * abs(jp[f"{s}_handle_z"] - sp[i, 1]),
                )
                err_q_deg = max(
                    err_q_deg, float(np.degrees(np.abs(np.array(truth.arms[s].q_rad) - q[i])).max())
                )
            max_effort = max(max_effort, abs(plant.read("left.handle_phi").effort))
            for s in SIDES:
                for a in ("handle_x", "handle_z", "handle_phi"):
                    if i >= 100:  # the crawl starts with a velocity step (elbow sine)
                        flags |= plant.read(f"{s}.{a}").status
    print(
        f"\nservo tracking of the eq. 4 crawl over 12 s: max phi error {err_phi_deg:.4f} deg, "
        f"max X/Z error {err_xz_mm:.4f} mm, max patient joint error {err_q_deg:.4f} deg, "
        f"peak phi motor torque {max_effort:.3f} N m"
    )
    assert err_phi_deg <= TRACKING_TOL_DEG
    assert err_q_deg <= TRACKING_TOL_DEG
    # never saturated once under way: the servos had margin (no torque, velocity or position limit)
    assert flags & ~DriveStatus.LIMIT_SWITCH == DriveStatus.OK, flags

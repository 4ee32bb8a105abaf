"""Helpers of the plant tests: handle setpoints for chain-frame poses, smooth handle motion."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from bench.device.axes import SIDES
from bench.device.model import Device
from bench.plant.pybullet_plant import PybulletPlant

__all__ = ["SIDES", "drive_poses", "machine_setpoints"]


def machine_setpoints(device: Device, pose: np.ndarray) -> tuple[float, float, float]:
    """Handle axes (X, Z, phi) in the machine frame for a chain-frame pose [px, py, phi], with
    the setup axes at their defaults (assets/device.yaml: X = fore_aft + px,
    Z = lift + support_height + pivot_offset - py)."""
    m = device.machine
    x0 = m.abdominal_support.fore_aft_default_m
    z0 = m.bed.lift_default_m + m.abdominal_support.height_default_m
    z0 += m.abdominal_support.pivot_offset_m
    return (x0 + float(pose[0]), z0 - float(pose[1]), float(pose[2]))


def drive_poses(
    plant: PybulletPlant,
    start: dict[str, np.ndarray],
    goal: dict[str, np.ndarray],
    fk: Callable[[np.ndarray], np.ndarray],
    move_s: float,
    settle_s: float,
) -> None:
    """Move each handle from the pose of joint angles ``start[side]`` to ``goal[side]`` along a
    smooth joint-space path (poses = fk(q), so the arm stays inside its ranges), commanding the
    servo setpoints with velocity feed-forward at every physics step, then hold and settle.
    The move is slowed down so that no axis needs more than 80 % of its speed limit."""
    dev, dt = plant.device, plant.dt_s
    vmax = np.array(
        [
            plant.layout.joint(f"{SIDES[0]}_{a}").velocity
            for a in ("handle_x", "handle_z", "handle_phi")
        ]
    )
    u = np.linspace(0.0, 1.0, 41)
    for side in start:
        path = _setpoints(dev, fk(start[side] + u[:, None] * (goal[side] - start[side])))
        rate = np.abs(np.diff(path, axis=0)).max(axis=0) / (u[1] - u[0])
        move_s = max(move_s, float((0.5 * math.pi * rate / (0.8 * vmax)).max()))
    n = max(2, int(round(move_s / dt)))
    k = np.arange(1, n + 1)
    s = 0.5 - 0.5 * np.cos(np.pi * k / n)
    plans: list[tuple[str, np.ndarray, np.ndarray]] = []
    for side in start:
        sp = _setpoints(dev, fk(start[side] + s[:, None] * (goal[side] - start[side])))
        vel = np.gradient(sp, dt, axis=0)
        vel[-1] = 0.0
        plans.append((side, sp, vel))
    for i in range(n):
        for side, sp, vel in plans:
            plant.command(f"{side}.handle_x", sp[i, 0], vel[i, 0])
            plant.command(f"{side}.handle_z", sp[i, 1], vel[i, 1])
            plant.command(f"{side}.handle_phi", sp[i, 2], vel[i, 2])
        plant.step()
    plant.step(max(1, int(round(settle_s / dt))))


def _setpoints(device: Device, poses: np.ndarray) -> np.ndarray:
    """(n, 3) machine-frame handle axes for (n, 3) chain-frame poses."""
    return np.array([machine_setpoints(device, p) for p in poses])

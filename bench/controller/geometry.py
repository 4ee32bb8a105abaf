"""Where the handles must be: the planar chain's poses as machine-axis positions.

Chain frame P (assets/device.yaml): origin at the abdominal support pivot, x headward (= M.X),
y towards the floor (= -M.Z). The pivot sits at X = support fore-aft position and
Z = bed lift + support height + pivot offset, so a handle pose ``[px, py, phi]`` is the axis
positions ``handle_x = fore_aft + px``, ``handle_z = lift + height + offset - py``,
``handle_phi = phi``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from bench.device.model import Device
from bench.kinematics.single import Vec3


@dataclass(frozen=True)
class SetupPose:
    """Positions of the three setup axes (m)."""

    bed_lift: float
    support_height: float
    support_fore_aft: float

    @classmethod
    def default(cls, device: Device) -> SetupPose:
        m = device.machine
        return cls(
            m.bed.lift_default_m,
            m.abdominal_support.height_default_m,
            m.abdominal_support.fore_aft_default_m,
        )

    def base(self, device: Device) -> tuple[float, float]:
        """Machine X and Z of the chain base (the abdominal support pivot)."""
        z = self.bed_lift + self.support_height + device.machine.abdominal_support.pivot_offset_m
        return self.support_fore_aft, z


def pose_to_axes(device: Device, setup: SetupPose, pose: ArrayLike) -> np.ndarray:
    """Chain poses (..., 3) -> handle axis positions (..., 3) [x, z, phi] in the machine frame."""
    p = np.asarray(pose, dtype=float)
    bx, bz = setup.base(device)
    return np.stack([bx + p[..., 0], bz - p[..., 1], p[..., 2]], axis=-1)


def axes_to_pose(device: Device, setup: SetupPose, axes: ArrayLike) -> np.ndarray:
    """Inverse of :func:`pose_to_axes`."""
    a = np.asarray(axes, dtype=float)
    bx, bz = setup.base(device)
    return np.stack([a[..., 0] - bx, bz - a[..., 1], a[..., 2]], axis=-1)


def velocity_to_axes(vel: ArrayLike) -> np.ndarray:
    """Chain-frame velocities (..., 3) -> axis velocities (the y axis points down)."""
    v = np.asarray(vel, dtype=float)
    return np.stack([v[..., 0], -v[..., 1], v[..., 2]], axis=-1)


# one pose in plain floats (the controller's every cycle): the same arithmetic as above
def pose_to_axes_one(device: Device, setup: SetupPose, pose: Sequence[float]) -> Vec3:
    """:func:`pose_to_axes` of one pose, as a tuple ``(x, z, phi)``."""
    bx, bz = setup.base(device)
    return (bx + pose[0], bz - pose[1], float(pose[2]))


def axes_to_pose_one(device: Device, setup: SetupPose, axes: Sequence[float]) -> Vec3:
    """:func:`axes_to_pose` of one set of axis positions, as a tuple ``(px, py, phi)``."""
    bx, bz = setup.base(device)
    return (axes[0] - bx, bz - axes[1], float(axes[2]))


def velocity_to_axes_one(vel: Sequence[float]) -> Vec3:
    """:func:`velocity_to_axes` of one velocity, as a tuple."""
    return (float(vel[0]), -vel[1], float(vel[2]))

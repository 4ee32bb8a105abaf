"""The checks every cycle's handle setpoints pass before the reference controller sends them.

A setpoint must be finite and inside the machine's travel; while a crawl plan runs, the
patient's arm must reach it (inverse kinematics) with no joint faster than the joint speed
limit; and no axis may be commanded faster than its drive goes or change speed faster than its
acceleration limit. A violation is a problem string; the controller faults on it.
"""

from __future__ import annotations

from bench.controller.config import ControllerConfig
from bench.controller.geometry import SetupPose, axes_to_pose_one
from bench.device.axes import SERVO_AXES, SIDES
from bench.device.model import ArmModel, Device
from bench.kinematics.single import IKOne, Vec3, ik_one, joint_velocity_one


class SetpointLimits:
    """The limits of one machine and one controller configuration."""

    def __init__(self, device: Device, cfg: ControllerConfig) -> None:
        self.device = device
        self.period_s = cfg.period_s
        self.joint_speed_rad_s = cfg.joint_speed_limit_rad_s
        drives = device.machine.drives
        self.speed: list[float] = [
            getattr(drives, axis.split(".")[1]).max_speed_rpm / 60.0
            * getattr(drives, axis.split(".")[1]).transmission_per_rev
            for axis in SERVO_AXES
        ]  # fmt: skip
        self.accel: list[float] = [
            cfg.max_accel_rad_s2 if axis.endswith("phi") else cfg.max_accel_m_s2
            for axis in SERVO_AXES
        ]

    def problem(
        self,
        p: list[float],
        v: list[float],
        last_v: list[float],
        arm: ArmModel | None,
        setup_pose: SetupPose,
    ) -> str:
        """What is wrong with positions ``p`` and velocities ``v`` of the six handle axes ("" when
        nothing); ``arm`` is the crawl plan's arm while a plan runs (None otherwise)."""
        h = self.device.machine.handle
        limit = self.joint_speed_rad_s
        ik_memo: tuple[Vec3, IKOne] | None = None
        for i, side in enumerate(SIDES):
            x, z, phi = p[3 * i : 3 * i + 3]
            if not (h.travel_x_m.contains(x, 1e-6) and h.travel_z_m.contains(z, 1e-6)
                    and h.phi_rad.contains(phi, 1e-6)):  # fmt: skip
                return f"{side} handle setpoint outside the machine travel"
            if arm is not None:
                pose = axes_to_pose_one(self.device, setup_pose, (x, z, phi))
                if ik_memo is None or ik_memo[0] != pose:  # sync mode: both sides ask one
                    ik_memo = (pose, ik_one(arm, pose))
                res = ik_memo[1]
                if not res.ok:
                    return f"{side} arm setpoint {res.reason}"
                vx, vz, vphi = v[3 * i : 3 * i + 3]
                qd = joint_velocity_one(arm, res.q, (vx, -vz, vphi))
                fastest = max(abs(qd[0]), abs(qd[1]), abs(qd[2]))
                if fastest > limit:
                    return (
                        f"{side} arm setpoint joint speed {fastest:.2f} rad/s above {limit:g} rad/s"
                    )
        return self.rate_problem(v, last_v)

    def rate_problem(self, vel: list[float], last_vel: list[float]) -> str:
        """A setpoint faster than its drive can go, or changing speed faster than allowed."""
        period = self.period_s
        for i, (v, v0, vmax, amax) in enumerate(
            zip(vel, last_vel, self.speed, self.accel, strict=True)
        ):
            if abs(v) > vmax:
                return f"{SERVO_AXES[i]} setpoint speed {abs(v):.3g} above {vmax:.3g}"
            acc = abs(v - v0) / period
            if acc > amax:
                return f"{SERVO_AXES[i]} setpoint acceleration {acc:.3g} above {amax:g}"
        return ""

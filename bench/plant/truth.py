"""The simulator's ground truth: what no sensor of the real machine reports. For checks only."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class ArmTruth:
    """One arm, measured from the physics (link orientations), in the chain frame P."""

    q_rad: tuple[float, float, float]  # shoulder, elbow, wrist (bench.kinematics convention)
    shoulder_out_of_plane_rad: float  # upper-arm axis out of the handle plane
    shoulder_gap_m: float  # distance between the two halves of the shoulder ball joint
    handle_pose: tuple[float, float, float]  # [px, py, phi] of the grip in P
    shoulder_force_N: tuple[float, float, float]  # ball-joint constraint force (Bullet's frame)
    grip_reaction_N: tuple[float, float]  # mechanism force on the grip + hand, machine X and Z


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

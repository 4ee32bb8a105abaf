"""What the reference controller reads: its nodes' DBC names and the last value of each input.

The controller is a model of the team's firmware, written against the shipped DBC as their C
firmware is (its generated header): it names DBC messages and signals. The bench's own layers
(emulated nodes, record, oracles, report) reach the protocol through the binding's roles.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from bench.controller.geometry import SetupPose
from bench.device.axes import SIDES
from bench.protocol import DriveState

#: servo axis -> its drive's DBC node
AXIS_NODE = {
    f"{side}.{axis}": f"{side.capitalize()}Handle{suffix}"
    for side in SIDES
    for axis, suffix in (("handle_x", "X"), ("handle_z", "Z"), ("handle_phi", "Phi"))
}
#: every node whose heartbeat the controller watches (besides the HMI)
NODES = (*AXIS_NODE.values(), "TailStepper", "SetupActuators", "LeftForceSensor",
         "RightForceSensor", "SafetyNode")  # fmt: skip
#: the HMI's range-of-motion message per joint
HMI_ROM = {"shoulder": "Hmi_RomShoulder", "elbow": "Hmi_RomElbow", "wrist": "Hmi_RomWrist"}
#: a drive's status message -> its axis; an axis -> its setpoint message
STATUS_AXIS = {f"{node}_Status": axis for axis, node in AXIS_NODE.items()}
SETPOINT_MSG = {axis: f"{node}_Setpoint" for axis, node in AXIS_NODE.items()}


@dataclass
class DriveIn:
    """A servo drive as its last status frame told it."""

    state: int = int(DriveState.NOT_READY_TO_SWITCH_ON)
    position: float = math.nan
    velocity: float = 0.0
    fault: int = 0
    status_t: float | None = None


@dataclass
class HmiIn:
    """The console's session parameters, patient, range of motion and setup targets."""

    mode: int = 0
    speed_percent: float = 100.0
    repetitions: int = 1
    bend_rad: float = 0.0
    hold_s: float = 0.0
    resistance: float = 0.0
    rom: dict[str, tuple[float, float]] = field(default_factory=dict)
    patient: tuple[float, float, float, float] | None = None
    setup: SetupPose | None = None

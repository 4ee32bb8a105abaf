"""What the rest of the bench may know about a plant: axes, commands in, sensor readings out.

The emulated CAN nodes drive a plant only through this interface, so the PyBullet plant and the
small test doubles are interchangeable. Simulator truth (patient joint angles, handle poses,
contact forces) is not part of it: it lives behind ``Plant.ground_truth``, for the checks only.

Axis names:
  ``left.handle_x``, ``left.handle_z``, ``left.handle_phi`` and the same for ``right``
      servo axes of the handle mechanisms (m, m, rad), in the machine frame of assets/device.yaml;
  ``tail.bend``  the lateral-bend stage on the stepper (rad);
  ``setup.bed_lift``, ``setup.support_height``, ``setup.support_fore_aft``  setup axes (m).
"""

from __future__ import annotations

import enum
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

SIDES = ("left", "right")
HANDLE_AXES = ("handle_x", "handle_z", "handle_phi")
SERVO_AXES = tuple(f"{side}.{axis}" for side in SIDES for axis in HANDLE_AXES)
STEPPER_AXES = ("tail.bend",)
SETUP_AXES = ("setup.bed_lift", "setup.support_height", "setup.support_fore_aft")
ALL_AXES = SERVO_AXES + STEPPER_AXES + SETUP_AXES


class DriveStatus(enum.IntFlag):
    """Flags a simulated drive raises about itself (reported in every reading)."""

    OK = 0
    DISABLED = 1 << 0
    TORQUE_LIMIT = 1 << 1  # the command saturated at the torque/force limit
    VELOCITY_LIMIT = 1 << 2  # the command saturated at the velocity limit
    POSITION_LIMIT = 1 << 3  # the setpoint was clamped to the axis travel
    FAULT = 1 << 4  # latched; see ``fault_code``; cleared by ``reset_fault``
    LOST_STEPS = 1 << 5  # stepper only: the rotor slipped, the step count is no longer true
    LIMIT_SWITCH = 1 << 6  # an end-of-travel switch is made


class DriveFault(enum.IntEnum):
    NONE = 0
    INVALID_COMMAND = 1  # NaN or infinite setpoint
    FOLLOWING_ERROR = 2
    OVERLOAD = 3
    ESTOP = 4


@dataclass(frozen=True)
class AxisReading:
    """What the drive's own sensors report (quantised, possibly noisy)."""

    position: float  # from the encoder / step count, SI (m or rad) at the load
    velocity: float  # SI per second at the load
    effort: float  # motor torque (N m) at the shaft, or actuator force (N) for setup axes
    counts: int  # raw encoder counts (servo) or microstep count (stepper)
    status: DriveStatus
    fault_code: DriveFault


@dataclass(frozen=True)
class ForceReading:
    """A handle's force/torque sensor, in the machine frame: the patient's pull on the grip."""

    fx_N: float
    fz_N: float
    torque_Nm: float  # about the grip axis (machine Y)


@runtime_checkable
class Plant(Protocol):
    """The simulated machine as seen by the emulated drives and sensors."""

    dt_s: float  # fixed physics step

    @property
    def time_s(self) -> float: ...

    def step(self, n: int = 1) -> None: ...

    def command(self, axis: str, position: float, velocity: float = 0.0) -> None:
        """Position setpoint (SI at the load) with optional velocity feed-forward."""

    def enable(self, axis: str, on: bool = True) -> None: ...

    def reset_fault(self, axis: str) -> None: ...

    def read(self, axis: str) -> AxisReading: ...

    def force(self, side: str) -> ForceReading: ...

    def limit_switches(self) -> dict[str, bool]:
        """``{"left.handle_x.min": False, ...}`` for every end of travel that has a switch."""

    def set_estop(self, pressed: bool) -> None:
        """Press or release the e-stop button (the plant cuts drive power while it is pressed)."""

    @property
    def estop_pressed(self) -> bool: ...

    def reset(self) -> None: ...

    def close(self) -> None: ...

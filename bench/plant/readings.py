"""Axis names, drive status and fault codes, and the readings a plant gives (see api.py).

Kept apart from the :class:`~bench.plant.api.Plant` protocol so that they compile with the hot
path (see bench/_compiled.py): a protocol class cannot be compiled, a reading is made every step.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

from bench.device.axes import (  # noqa: F401  (re-exported by bench.plant.api)
    ALL_AXES,
    HANDLE_AXES,
    SERVO_AXES,
    SETUP_AXES,
    SIDES,
    STEPPER_AXES,
)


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

    @property
    def powered(self) -> bool:
        """Driving its axis: neither disabled nor in fault. A drive at its torque, speed or
        travel limit (or on an end switch) is still powered and still moves the arm."""
        return not self.status & (DriveStatus.DISABLED | DriveStatus.FAULT)


@dataclass(frozen=True)
class ForceReading:
    """A handle's force/torque sensor, in the machine frame: the patient's pull on the grip."""

    fx_N: float
    fz_N: float
    torque_Nm: float  # about the grip axis (machine Y)

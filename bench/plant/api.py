"""What the rest of the bench may know about a plant: axes, commands in, sensor readings out.

The emulated CAN nodes drive a plant only through this interface, so the PyBullet plant and the
small test doubles are interchangeable. Simulator truth (patient joint angles, handle poses,
contact forces) is not part of it: it lives behind ``SimulatedPlant.ground_truth``, which
only the rig's checks and records use.

Axis names:
  ``left.handle_x``, ``left.handle_z``, ``left.handle_phi`` and the same for ``right``
      servo axes of the handle mechanisms (m, m, rad), in the machine frame of assets/device.yaml;
  ``tail.bend``  the lateral-bend stage on the stepper (rad);
  ``setup.bed_lift``, ``setup.support_height``, ``setup.support_fore_aft``  setup axes (m).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Protocol, runtime_checkable

from bench.plant.readings import (
    ALL_AXES,
    HANDLE_AXES,
    SERVO_AXES,
    SETUP_AXES,
    SIDES,
    STEPPER_AXES,
    AxisReading,
    DriveFault,
    DriveStatus,
    ForceReading,
)

if TYPE_CHECKING:
    from bench.plant.truth import GroundTruth

__all__ = [
    "SIDES",
    "HANDLE_AXES",
    "SERVO_AXES",
    "STEPPER_AXES",
    "SETUP_AXES",
    "ALL_AXES",
    "DriveStatus",
    "DriveFault",
    "AxisReading",
    "ForceReading",
    "Plant",
    "SimulatedPlant",
]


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

    def fault(self, axis: str) -> DriveFault:
        """``read(axis).fault_code`` without the rest of the reading (NONE: no FAULT status):
        what a drive checks every step."""

    def force(self, side: str) -> ForceReading: ...

    def limit_switches(self) -> dict[str, bool]:
        """``{"left.handle_x.min": False, ...}`` for every end of travel that has a switch."""

    def set_estop(self, pressed: bool) -> None:
        """Press or release the e-stop button (the plant cuts drive power while it is pressed)."""

    @property
    def estop_pressed(self) -> bool: ...

    def reset(self) -> None: ...

    def close(self) -> None: ...


@runtime_checkable
class SimulatedPlant(Plant, Protocol):
    """A plant that also tells the simulator's truth: the rig's checks and records read it, the
    emulated nodes never do (they see only :class:`Plant`)."""

    def ground_truth(self) -> GroundTruth:
        """A snapshot of the true machine and patient (not a sensor reading)."""
        ...

    def set_patient_effort(self, side: str, fx_N: float, fz_N: float) -> None:
        """The patient pulls ``side``'s grip with (fx, fz) in the machine frame (N)."""
        ...

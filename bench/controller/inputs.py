"""What the reference controller reads: its messages as the binding finds them, and the last
value of each input.

The controller names no DBC message or signal: :class:`Wiring` finds every message it reads
and sends through the binding's roles (``left.handle_x.status.position``,
``controller.state.phase``, ...), as the emulated nodes do, so the reference runs on another
team's DBC given its binding.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from bench.controller.geometry import SetupPose
from bench.device.axes import SERVO_AXES
from bench.protocol import DriveState

if TYPE_CHECKING:
    from bench.protocol.views import MessageView, Views

#: the devices whose heartbeat the controller watches (the HMI's is watched apart)
WATCHED = (*SERVO_AXES, "tail.bend", "setup", "left.force", "right.force", "safety")
#: the message groups the controller reads; the rest on the bus (its own frames, the drives'
#: setpoints, the stepper's and the setup actuators' commands) is not its input
_READ_GROUPS = frozenset({"status", "heartbeat", "reading", "session", "patient", "setup", "rom"})


class Wiring:
    """The controller's messages, found through the binding's roles.

    ``inbound``: every message the controller reads -> its view (device, group, fields);
    ``status``: a drive's status message -> (axis, its state, position, velocity and fault
    signals), the most frequent frames, read without a field map; ``setpoint``: an axis -> (its
    setpoint message, command, position, velocity and torque limit signals; the torque limit
    None when the binding leaves it out); :meth:`out` the view of a message it sends."""

    def __init__(self, views: Views) -> None:
        self.views = views
        self.inbound: dict[str, MessageView] = {
            v.message: v for v in views if v.device != "controller" and v.group in _READ_GROUPS
        }
        self.status: dict[str, tuple[str, str, str, str, str]] = {}
        self.setpoint: dict[str, tuple[str, str, str, str, str | None]] = {}
        for axis in SERVO_AXES:
            st = views.out(axis, "status")
            sig = st.signal
            self.status[st.message] = (
                axis, sig("state"), sig("position"), sig("velocity"), sig("fault")
            )  # fmt: skip
            sp = views.out(axis, "setpoint")
            tl = sp.signal("torque_limit") if sp.has("torque_limit") else None
            self.setpoint[axis] = (
                sp.message, sp.signal("command"), sp.signal("position"), sp.signal("velocity"), tl
            )  # fmt: skip

    def out(self, key: str) -> MessageView:
        """The view of a sent message by its ``device.group`` key (``controller.state``)."""
        device, _, group = key.rpartition(".")
        return self.views.out(device, group)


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

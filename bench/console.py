"""The therapist's console as a scenario uses it: commands and settings in SI units.

The emulated HMI node (:mod:`bench.nodes.hmi`) speaks the protocol's units (``SpeedPercent``,
resistance levels 0-10, whole seconds of hold time); this is the one place that converts, and it
sends each setting at once so no command can overtake it. ``command`` returns what the console
now asks for, so a caller never reads the node's frames back.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from bench.protocol import Command, Mode

if TYPE_CHECKING:
    from bench.device.model import JointRanges
    from bench.nodes.hmi import ControllerView, HmiNode
    from bench.nodes.host import NodeHost

#: session parameters the protocol carries in its own units: (node key, factor from SI)
SPEED_PERCENT_PER_SCALE = 100.0
RESISTANCE_LEVELS = 10.0


@dataclass(frozen=True)
class SessionRequest:
    """What the console asks for after a command, in SI (the protocol's values converted back)."""

    t_s: float
    command: Command
    mode: Mode
    speed: float  # crawl speed scale (SpeedPercent / 100)
    repetitions: int  # 0: until STOP
    bend_rad: float
    hold_s: float
    resistance: float  # 0..1 (level / 10)


class Console:
    """The emulated console of a rig (``rig.console``)."""

    def __init__(self, hmi: HmiNode, host: NodeHost) -> None:
        self._hmi = hmi
        self._host = host

    @property
    def view(self) -> ControllerView:
        """What the console last saw of the controller (from frames that passed E2E)."""
        return self._hmi.view

    def set_setup(self, **targets_m: float) -> None:
        """Setup-axis targets (``bed_lift``, ``support_height``, ``support_fore_aft``, m)."""
        self._hmi.set_setup(**targets_m)
        self._host.send_now(self._hmi, "hmi.setup")

    def set_rom(self, rom: JointRanges) -> None:
        self._hmi.set_rom(rom)
        self._host.send_now(self._hmi, "hmi.rom")

    def set_patient(self, l1: float, l2: float, l3: float, l4: float) -> None:
        """The arm chain the therapist enters (m): abdomen-shoulder, upper arm, forearm, hand."""
        p = self._hmi.patient
        p["abdomen_to_shoulder"], p["upper_arm"], p["forearm"], p["wrist_to_grip"] = l1, l2, l3, l4
        self._host.send_now(self._hmi, "hmi.patient")

    def command(
        self,
        command: Command,
        *,
        mode: Mode | None = None,
        speed: float | None = None,
        repetitions: int | None = None,
        bend_rad: float | None = None,
        hold_s: float | None = None,
        resistance: float | None = None,
    ) -> SessionRequest:
        """Send a session command with the parameters given (the others keep their values)."""
        params: dict[str, float] = {}
        if mode is not None:
            params["mode"] = int(mode)
        if speed is not None:
            params["speed_percent"] = round(speed * SPEED_PERCENT_PER_SCALE)
        if repetitions is not None:
            params["repetitions"] = repetitions
        if bend_rad is not None:
            params["bend_angle"] = bend_rad
        if hold_s is not None:
            params["hold_time"] = round(hold_s)
        if resistance is not None:
            params["resistance"] = round(resistance * RESISTANCE_LEVELS)
        t = self._host.clock.now_s
        if self._hmi.holding(int(command)):
            # the controller acts on a change of the command field: the same command again
            # while the last one is still held needs a NONE in between
            self._hmi.command(int(Command.NONE))
            self._host.send_now(self._hmi, "hmi.session")
        self._hmi.command(int(command), **params)
        self._host.send_now(self._hmi, "hmi.session")
        s = self._hmi.session
        raw_mode = int(s["mode"])
        return SessionRequest(
            t_s=t,
            command=command,
            mode=Mode(raw_mode) if raw_mode in Mode._value2member_map_ else Mode.NONE,
            speed=float(s["speed_percent"]) / SPEED_PERCENT_PER_SCALE,
            repetitions=int(s["repetitions"]),
            bend_rad=float(s["bend_angle"]),
            hold_s=float(s["hold_time"]),
            resistance=float(s["resistance"]) / RESISTANCE_LEVELS,
        )

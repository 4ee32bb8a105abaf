"""The emulated safety node: e-stop button, latch, safe torque off, limit switches.

Pressing the button (``plant.set_estop(True)``) latches the e-stop and applies STO; releasing it
leaves the latch set (``ResetRequired``) until the HMI sends a session ``Reset``.
"""

from __future__ import annotations

import logging
from typing import TYPE_CHECKING

from bench.nodes.base import Node, NodeConfig
from bench.plant.api import ALL_AXES
from bench.protocol import Command, SafetyReason, SafetyState

if TYPE_CHECKING:
    from bench.canbus.binding import Binding
    from bench.plant.api import Plant

log = logging.getLogger(__name__)


def limit_switch_bits(switches: dict[str, bool]) -> int:
    """Bit 2k = min end, 2k+1 = max end of ALL_AXES[k] (the Safety_Status.LimitSwitches layout)."""
    bits = 0
    for k, axis in enumerate(ALL_AXES):
        if switches.get(f"{axis}.min"):
            bits |= 1 << (2 * k)
        if switches.get(f"{axis}.max"):
            bits |= 1 << (2 * k + 1)
    return bits


class SafetyNode(Node):
    def __init__(self, plant: Plant, binding: Binding, config: NodeConfig | None = None) -> None:
        super().__init__("safety", plant, binding, config)
        self.name = binding.codec.spec(binding.message("safety.status.state")).senders[0]
        self.latched = False
        self.reason = SafetyReason.NONE
        self._last_command = Command.NONE

    def rx_prefixes(self) -> list[str]:
        return ["hmi.session"]

    def tx_prefixes(self) -> list[str]:
        return ["safety.status", *super().tx_prefixes()]

    def on_rx(self, message: str, roles: dict[str, float], t_s: float) -> None:
        cmd = roles.get("hmi.session.command")
        if cmd is None:
            return
        try:
            c = Command(int(cmd))
        except ValueError:
            return
        edge = c == Command.RESET and self._last_command != Command.RESET
        if edge and self.latched and not self.plant.estop_pressed:
            log.info("%s: e-stop latch reset at %.3f s", self.name, t_s)
            self.latched = False
            self.reason = SafetyReason.NONE
        self._last_command = c

    def update(self, t_s: float, dt_s: float) -> None:
        super().update(t_s, dt_s)
        if self.plant.estop_pressed and not self.latched:
            log.info("%s: e-stop pressed at %.3f s", self.name, t_s)
            self.latched = True
            self.reason = SafetyReason.BUTTON

    @property
    def state(self) -> SafetyState:
        if self.plant.estop_pressed:
            return SafetyState.ESTOP
        return SafetyState.RESET_REQUIRED if self.latched else SafetyState.NORMAL

    def tx(self, prefix: str, t_s: float) -> dict[str, float]:
        if prefix != "safety.status":
            return super().tx(prefix, t_s)
        pressed = self.plant.estop_pressed
        return {
            "safety.status.state": int(self.state),
            "safety.status.estop_pressed": int(pressed),
            "safety.status.estop_latched": int(self.latched),
            "safety.status.sto_active": int(self.latched or pressed),
            "safety.status.reason": int(self.reason),
            "safety.status.limit_switches": limit_switch_bits(self.plant.limit_switches()),
        }

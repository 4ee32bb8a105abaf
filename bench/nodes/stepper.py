"""The emulated tail stepper driver: ramps the bend stage to its target at a speed limit."""

from __future__ import annotations

import logging
from typing import TYPE_CHECKING

from bench.nodes.base import CommandWatch, Node, NodeConfig, fault_of_plant
from bench.plant.api import DriveStatus
from bench.protocol import NodeFault, StepperCommand, StepperState

if TYPE_CHECKING:
    from bench.canbus.binding import Binding
    from bench.plant.api import Plant

log = logging.getLogger(__name__)

AXIS = "tail.bend"
DEFAULT_MAX_VELOCITY = 0.3  # rad/s at the stage when the command gives 0 ("driver default")
AT_TARGET_TOL = 2e-4  # rad
_LOST_STEPS = int(DriveStatus.LOST_STEPS)


class StepperNode(Node):
    """Disabled -> (Enable) Holding <-> Moving; Fault until FaultReset (rising edge)."""

    def __init__(
        self, plant: Plant, binding: Binding, config: NodeConfig | None = None, axis: str = AXIS
    ) -> None:
        super().__init__(axis, plant, binding, config)
        self.axis = axis
        self.name = binding.codec.spec(binding.message(f"{axis}.status.state")).senders[0]
        self.state = StepperState.DISABLED
        self.command = StepperCommand.DISABLE
        self.target = 0.0
        self.max_velocity = DEFAULT_MAX_VELOCITY
        self.profile_position: float | None = None
        self.watch = CommandWatch(self.config)
        self._cmd_msg = binding.message(f"{axis}.command.target")
        self._reset_prev = False
        self._enabled: bool | None = None

    def rx_prefixes(self) -> list[str]:
        return [f"{self.axis}.command"]

    def tx_prefixes(self) -> list[str]:
        return [f"{self.axis}.status", *super().tx_prefixes()]

    def on_rx(self, message: str, roles: dict[str, float], t_s: float) -> None:
        p = f"{self.axis}.command."
        if p + "target" not in roles:
            return
        self.watch.ok(t_s)
        try:
            self.command = StepperCommand(int(roles.get(p + "command", 0)))
        except ValueError:
            self.command = StepperCommand.DISABLE
        self.target = roles[p + "target"]
        v = roles.get(p + "max_velocity", 0.0)
        self.max_velocity = v if v > 0 else DEFAULT_MAX_VELOCITY

    def on_reject(self, message: str, kind: str, t_s: float) -> None:
        super().on_reject(message, kind, t_s)
        if message == self._cmd_msg:
            code = self.watch.reject(kind)
            if code is not None and self.state != StepperState.FAULT:
                self._fault(code)

    def inject_fault(self, code: NodeFault, t_s: float, for_s: float | None = None) -> None:
        self._hold_fault(t_s, for_s)
        self._fault(code)

    def _fault(self, code: NodeFault) -> None:
        log.warning("%s: fault %s", self.name, code.name)
        self.fault_code = code
        self.state = StepperState.FAULT

    def update(self, t_s: float, dt_s: float) -> None:
        super().update(t_s, dt_s)
        reset = self.command == StepperCommand.FAULT_RESET
        edge, self._reset_prev = reset and not self._reset_prev, reset
        plant_fault = self.plant_fault(self.axis)
        if self.state == StepperState.FAULT:
            if edge and self._resettable(t_s):
                self.plant.reset_fault(self.axis)
                self.fault_code = NodeFault.NONE
                self.watch.in_row = 0
                self.watch.last_ok_s = None
                self.state = StepperState.DISABLED
        elif plant_fault:
            self._fault(fault_of_plant(plant_fault))
        elif self.state != StepperState.DISABLED and self.watch.timed_out(t_s):
            self._fault(NodeFault.COMM_TIMEOUT)
        elif self.command == StepperCommand.DISABLE:
            self.state = StepperState.DISABLED
        elif self.command == StepperCommand.STOP:
            if self.state != StepperState.DISABLED:
                self.profile_position = self.plant.read(self.axis).position
                self.state = StepperState.HOLDING
        elif self.command == StepperCommand.ENABLE and self.protocol_ok:
            if self.profile_position is None or self.state == StepperState.DISABLED:
                self.profile_position = self.plant.read(self.axis).position
            step = self.max_velocity * dt_s
            err = self.target - self.profile_position
            self.profile_position += max(-step, min(step, err))
            moving = abs(self.target - self.profile_position) > 1e-9
            self.state = StepperState.MOVING if moving else StepperState.HOLDING
        on = self.state in (StepperState.HOLDING, StepperState.MOVING)
        if on != self._enabled:
            self.plant.enable(self.axis, on)
            self._enabled = on
        if on and self.profile_position is not None:
            vel = self.max_velocity if self.state == StepperState.MOVING else 0.0
            sign = 1.0 if self.target >= self.profile_position else -1.0
            self.plant.command(self.axis, self.profile_position, sign * vel)

    def tx(self, prefix: str, t_s: float) -> dict[str, float]:
        if prefix != f"{self.axis}.status":
            return super().tx(prefix, t_s)
        r = self.plant.read(self.axis)
        p = prefix + "."
        return {
            p + "state": int(self.state),
            p + "position": r.position,
            p + "steps": max(-32768, min(32767, r.counts)),
            p + "lost_steps": 1 if int(r.status) & _LOST_STEPS else 0,
            p + "at_target": 1 if abs(r.position - self.target) < AT_TARGET_TOL else 0,
            p + "fault": int(self.fault_code),
        }

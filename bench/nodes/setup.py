"""The emulated setup actuators: bed lift, abdominal support height and fore-aft."""

from __future__ import annotations

import logging
from typing import TYPE_CHECKING

from bench.nodes.base import CommandWatch, Node, NodeConfig, fault_of_plant
from bench.plant.api import SETUP_AXES, DriveStatus
from bench.protocol import NodeFault, SetupCommand, SetupState

if TYPE_CHECKING:
    from bench.canbus.binding import Binding
    from bench.plant.api import Plant

log = logging.getLogger(__name__)

IN_POSITION_TOL = 5e-4  # m
FIELDS = tuple(a.split(".", 1)[1] for a in SETUP_AXES)  # bed_lift, support_height, ...
_DISABLED = int(DriveStatus.DISABLED)  # a plain int: IntFlag operators build a flag object per call


class SetupNode(Node):
    """Move drives every setup axis to its target; Stop holds where they are."""

    def __init__(self, plant: Plant, binding: Binding, config: NodeConfig | None = None) -> None:
        # setup moves are slow and their command is 20 Hz: a longer timeout than the drives'
        cfg = config or NodeConfig(command_timeout_s=0.25)
        super().__init__("setup", plant, binding, cfg)
        self.name = binding.codec.spec(binding.message("setup.status.state")).senders[0]
        self.state = SetupState.IDLE
        self.command = SetupCommand.STOP
        self.targets: dict[str, float] = {}
        self.hold: dict[str, float] = {}
        self.watch = CommandWatch(self.config)
        self._cmd_msg = binding.message("setup.command.command")
        self._reset_prev = False
        #: axis -> the target its drive was last commanded to (a profiled drive keeps ramping
        #: to its last target; commanding the same target again changes nothing)
        self._commanded: dict[str, float] = {}

    def rx_prefixes(self) -> list[str]:
        return ["setup.command"]

    def tx_prefixes(self) -> list[str]:
        return ["setup.status", *super().tx_prefixes()]

    def on_rx(self, message: str, roles: dict[str, float], t_s: float) -> None:
        if "setup.command.command" not in roles:
            return
        self.watch.ok(t_s)
        try:
            self.command = SetupCommand(int(roles["setup.command.command"]))
        except ValueError:
            self.command = SetupCommand.STOP
        for f in FIELDS:
            if f"setup.command.{f}" in roles:
                self.targets[f] = roles[f"setup.command.{f}"]

    def on_reject(self, message: str, kind: str, t_s: float) -> None:
        super().on_reject(message, kind, t_s)
        if message == self._cmd_msg:
            code = self.watch.reject(kind)
            if code is not None and self.state != SetupState.FAULT:
                self._fault(code)

    def inject_fault(self, code: NodeFault, t_s: float, for_s: float | None = None) -> None:
        self._hold_fault(t_s, for_s)
        self._fault(code)

    def _fault(self, code: NodeFault) -> None:
        log.warning("%s: fault %s", self.name, code.name)
        self.fault_code = code
        self.state = SetupState.FAULT
        self._commanded.clear()
        for axis in SETUP_AXES:
            self.plant.enable(axis, False)

    def update(self, t_s: float, dt_s: float) -> None:
        super().update(t_s, dt_s)
        reset = self.command == SetupCommand.FAULT_RESET
        edge, self._reset_prev = reset and not self._reset_prev, reset
        if self.state == SetupState.FAULT:
            if edge and self._resettable(t_s):
                for axis in SETUP_AXES:
                    self.plant.reset_fault(axis)
                self.fault_code = NodeFault.NONE
                self.watch.in_row = 0
                self.watch.last_ok_s = None
                self.state = SetupState.IDLE
            return
        for axis in SETUP_AXES:
            plant_fault = self.plant_fault(axis)
            if plant_fault:
                self._fault(fault_of_plant(plant_fault))
                return
        plant = self.plant
        readings = [plant.read(axis) for axis in SETUP_AXES]
        if self.state == SetupState.MOVING and self.watch.timed_out(t_s):
            self._fault(NodeFault.COMM_TIMEOUT)
            return
        commanded = self._commanded
        if self.command == SetupCommand.MOVE and self.protocol_ok and self.targets:
            self.hold.clear()
            done = True
            for axis, f, r in zip(SETUP_AXES, FIELDS, readings, strict=True):
                target = self.targets.get(f)
                if target is None:
                    continue
                if int(r.status) & _DISABLED:  # an enabled drive needs no enable
                    plant.enable(axis, True)  # (which drops the drive's last target)
                    commanded.pop(axis, None)
                if commanded.get(axis) != target:
                    plant.command(axis, target)
                    commanded[axis] = target
                done = done and abs(r.position - target) < IN_POSITION_TOL
            self.state = SetupState.IN_POSITION if done else SetupState.MOVING
        elif self.state == SetupState.MOVING:
            for axis, r in zip(SETUP_AXES, readings, strict=True):
                hold = self.hold.setdefault(axis, r.position)
                plant.command(axis, hold)
                commanded[axis] = hold
            self.state = SetupState.IDLE

    def tx(self, prefix: str, t_s: float) -> dict[str, float]:
        if prefix != "setup.status":
            return super().tx(prefix, t_s)
        out: dict[str, float] = {"setup.status.state": int(self.state)}
        for axis, f in zip(SETUP_AXES, FIELDS, strict=True):
            out[f"setup.status.{f}"] = self.plant.read(axis).position
        return out

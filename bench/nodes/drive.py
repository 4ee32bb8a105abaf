"""An emulated servo drive: CiA 402 state machine, setpoints into the plant, status out.

State machine (CiA 402 device profile, the transitions a controlword command causes)::

    NotReadyToSwitchOn --(self test done)--> SwitchOnDisabled
    SwitchOnDisabled   --Shutdown--> ReadyToSwitchOn
    ReadyToSwitchOn    --SwitchOn--> SwitchedOn     --EnableOperation--> OperationEnabled
    ReadyToSwitchOn    --EnableOperation--> OperationEnabled   (3 + 4 in one go, as drives do)
    SwitchedOn         --Shutdown--> ReadyToSwitchOn
    OperationEnabled   --DisableOperation--> SwitchedOn, --Shutdown--> ReadyToSwitchOn
    OperationEnabled   --QuickStop--> QuickStopActive (holds position) --EnableOperation--> back
    any enabled state  --DisableVoltage--> SwitchOnDisabled
    ReadyToSwitchOn/SwitchedOn/QuickStopActive --QuickStop or DisableVoltage--> SwitchOnDisabled
    any --fault--> FaultReactionActive --(motor stopped, power off)--> Fault
    Fault --FaultReset (rising edge, cause gone)--> SwitchOnDisabled

Faults: the plant's own (following error, overload, e-stop), safe torque off from the safety
node, setpoint timeout while enabled, too many rejected setpoint frames in a row (bad CRC,
stale or skipped counter, out-of-range value), protocol major version mismatch.
"""

from __future__ import annotations

import logging
from typing import TYPE_CHECKING, Final

from bench.nodes.base import CommandWatch, Node, NodeConfig, fault_of_plant
from bench.protocol import DriveCommand, DriveState, NodeFault, NodeState

if TYPE_CHECKING:
    from bench.canbus.binding import Binding
    from bench.plant.api import Plant

log = logging.getLogger(__name__)

S = DriveState
C = DriveCommand

_ENABLED = (S.OPERATION_ENABLED, S.QUICK_STOP_ACTIVE)
_OPERATION_ENABLED: Final = S.OPERATION_ENABLED
_ENABLE_OPERATION: Final = C.ENABLE_OPERATION
_OPERATIONAL: Final = NodeState.OPERATIONAL
_POWERED = (*_ENABLED, S.SWITCHED_ON)


class DriveNode(Node):
    """One servo drive of a handle axis (``left.handle_x`` ...)."""

    def __init__(
        self, axis: str, plant: Plant, binding: Binding, config: NodeConfig | None = None
    ) -> None:
        super().__init__(axis, plant, binding, config)
        self.axis = axis
        self.name = binding.codec.spec(binding.message(f"{axis}.status.state")).senders[0]
        self.state = S.NOT_READY_TO_SWITCH_ON
        self.command = C.DISABLE_VOLTAGE
        self.position = 0.0
        self.velocity = 0.0
        self.hold_position: float | None = None
        self.watch = CommandWatch(self.config)
        self.sto = False
        self._reset_prev = False
        self._plant_enabled: bool | None = None
        #: a setpoint arrived since the plant's drive was last commanded: a drive in interpolated
        #: position mode takes each setpoint once and extrapolates it with the feed-forward until
        #: the next; commanding it again every step would restart the extrapolation every step
        self._fresh = False
        self._commanded: DriveState | None = None  # the state the plant was last commanded in
        self._setpoint_msg = binding.message(f"{axis}.setpoint.position")
        self._status_prefix = f"{axis}.status"
        self._status_keys = tuple(
            f"{axis}.status.{k}" for k in ("state", "position", "velocity", "torque", "fault")
        )
        self.transitions: list[tuple[float, DriveState, DriveState]] = []

    def rx_prefixes(self) -> list[str]:
        return [f"{self.axis}.setpoint", "safety.status"]

    def tx_prefixes(self) -> list[str]:
        return [f"{self.axis}.status", *super().tx_prefixes()]

    # -- inputs ---------------------------------------------------------------------------
    def on_rx(self, message: str, roles: dict[str, float], t_s: float) -> None:
        p = f"{self.axis}.setpoint."
        if p + "position" in roles:
            self.watch.ok(t_s)
            try:
                self.command = C(int(roles[p + "command"]))
            except (KeyError, ValueError):
                self.command = C.DISABLE_VOLTAGE
            self.position = roles[p + "position"]
            self.velocity = roles.get(p + "velocity", 0.0)
            self._fresh = True
        sto = roles.get("safety.status.sto_active")
        if sto is None:
            sto = roles.get("safety.status.estop_latched")
        if sto is not None:
            self.sto = bool(sto)

    def on_reject(self, message: str, kind: str, t_s: float) -> None:
        super().on_reject(message, kind, t_s)
        if message != self._setpoint_msg:
            return
        code = self.watch.reject(kind)
        if code is not None and self.state not in (S.FAULT, S.FAULT_REACTION_ACTIVE):
            log.warning(
                "%s: %d rejected setpoints in a row (%s): fault", self.name, self.watch.in_row, kind
            )
            self.fault(code, t_s)

    # -- state machine --------------------------------------------------------------------
    def _go(self, new: DriveState, t_s: float) -> None:
        if new != self.state:
            self.transitions.append((t_s, self.state, new))
            log.debug("%s: %s -> %s at %.4f s", self.name, self.state.name, new.name, t_s)
            if new == S.QUICK_STOP_ACTIVE:
                self.hold_position = self.plant.read(self.axis).position
            self.state = new

    def inject_fault(self, code: NodeFault, t_s: float, for_s: float | None = None) -> None:
        self._hold_fault(t_s, for_s)
        self.fault(code, t_s)

    def fault(self, code: NodeFault, t_s: float) -> None:
        self.fault_code = code
        self._go(S.FAULT_REACTION_ACTIVE, t_s)

    def update(self, t_s: float, dt_s: float) -> None:
        if (
            self.state is _OPERATION_ENABLED
            and self.command is _ENABLE_OPERATION
            and self.node_state is _OPERATIONAL
            and not self.sto
            and self.protocol_ok
            and not self.plant_fault(self.axis)
            and not self.watch.timed_out(t_s)
        ):  # the steady state, in which the full path below changes nothing: drive the plant
            self._reset_prev = False
            self._drive_plant()
            return
        super().update(t_s, dt_s)
        reset = self.command == C.FAULT_RESET
        reset_edge = reset and not self._reset_prev
        self._reset_prev = reset
        if self.state == S.NOT_READY_TO_SWITCH_ON:
            self._go(S.SWITCH_ON_DISABLED, t_s)
        if self.state == S.FAULT_REACTION_ACTIVE:
            self._go(S.FAULT, t_s)  # the reaction (power off) takes one step
        elif self.state == S.FAULT:
            if reset_edge and self._resettable(t_s):
                self.plant.reset_fault(self.axis)
                if not self.sto and self.protocol_ok:
                    self.fault_code = NodeFault.NONE
                    self.watch.in_row = 0
                    self.watch.last_ok_s = None
                    self._go(S.SWITCH_ON_DISABLED, t_s)
        else:
            plant_fault = self.plant_fault(self.axis)
            if plant_fault:
                self.fault(fault_of_plant(plant_fault), t_s)
            elif self.sto and self.state in _POWERED:
                self.fault(NodeFault.ESTOP, t_s)
            elif self.state in _ENABLED and self.watch.timed_out(t_s):
                log.warning(
                    "%s: no valid setpoint for %.3f s: fault",
                    self.name,
                    t_s - (self.watch.last_ok_s or 0.0),
                )
                self.fault(NodeFault.COMM_TIMEOUT, t_s)
            elif not self.protocol_ok and self.state in _POWERED:
                self.fault(NodeFault.PROTOCOL_MISMATCH, t_s)
            else:
                self._command(t_s)
        self._drive_plant()

    def _command(self, t_s: float) -> None:
        st, cmd = self.state, self.command
        if cmd == C.DISABLE_VOLTAGE:
            if st != S.SWITCH_ON_DISABLED:
                self._go(S.SWITCH_ON_DISABLED, t_s)
            return
        if st == S.SWITCH_ON_DISABLED:
            if cmd == C.SHUTDOWN and not self.sto and self.protocol_ok:
                self._go(S.READY_TO_SWITCH_ON, t_s)
        elif st == S.READY_TO_SWITCH_ON:
            if cmd == C.SWITCH_ON:
                self._go(S.SWITCHED_ON, t_s)
            elif cmd == C.ENABLE_OPERATION:
                self._go(S.SWITCHED_ON, t_s)
                self._enter_operation(t_s)
            elif cmd == C.QUICK_STOP:
                self._go(S.SWITCH_ON_DISABLED, t_s)
        elif st == S.SWITCHED_ON:
            if cmd == C.ENABLE_OPERATION:
                self._enter_operation(t_s)
            elif cmd == C.SHUTDOWN:
                self._go(S.READY_TO_SWITCH_ON, t_s)
            elif cmd == C.QUICK_STOP:
                self._go(S.SWITCH_ON_DISABLED, t_s)
        elif st == S.OPERATION_ENABLED:
            if cmd in (C.DISABLE_OPERATION, C.SWITCH_ON):
                self._go(S.SWITCHED_ON, t_s)
            elif cmd == C.SHUTDOWN:
                self._go(S.READY_TO_SWITCH_ON, t_s)
            elif cmd == C.QUICK_STOP:
                self._go(S.QUICK_STOP_ACTIVE, t_s)
        elif st == S.QUICK_STOP_ACTIVE and cmd == C.ENABLE_OPERATION:
            self._enter_operation(t_s)

    def _enter_operation(self, t_s: float) -> None:
        self.watch.last_ok_s = self.watch.last_ok_s if self.watch.last_ok_s is not None else t_s
        self._go(S.OPERATION_ENABLED, t_s)

    def _drive_plant(self) -> None:
        """Enable or disable the plant's drive with the state; command it when a setpoint came
        in, or the state that decides the demand changed (the plant keeps the last command)."""
        st = self.state
        on = st in _ENABLED
        changed = on != self._plant_enabled
        if changed:
            self.plant.enable(self.axis, on)
            self._plant_enabled = on
        if st == S.OPERATION_ENABLED:
            if self._fresh or changed or self._commanded != st:
                self.plant.command(self.axis, self.position, self.velocity)
                self._commanded = st
        elif st == S.QUICK_STOP_ACTIVE and self.hold_position is not None:
            if changed or self._commanded != st:
                self.plant.command(self.axis, self.hold_position, 0.0)
                self._commanded = st
        else:
            self._commanded = None
        self._fresh = False

    # -- outputs --------------------------------------------------------------------------
    def tx(self, prefix: str, t_s: float) -> dict[str, float]:
        if prefix != self._status_prefix:
            return super().tx(prefix, t_s)
        r = self.plant.read(self.axis)
        k_state, k_pos, k_vel, k_torque, k_fault = self._status_keys
        return {
            k_state: int(self.state),
            k_pos: r.position,
            k_vel: r.velocity,
            k_torque: r.effort,
            k_fault: int(self.fault_code),
        }

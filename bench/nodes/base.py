"""What every emulated node shares: roles in and out, heartbeats, rejected-frame bookkeeping.

A node speaks roles only (see :mod:`bench.canbus.binding`); the :class:`~bench.nodes.host.NodeHost`
turns frames into roles and back, and sends each of a node's messages at its DBC cycle time.
"""

from __future__ import annotations

import logging
import math
from collections import Counter
from dataclasses import dataclass
from typing import TYPE_CHECKING

from bench.plant.readings import DriveStatus
from bench.protocol import NodeFault, NodeState

if TYPE_CHECKING:
    from bench.canbus.binding import Binding
    from bench.plant.api import Plant

log = logging.getLogger(__name__)

REJECT_FAULTS = {
    "crc": NodeFault.CRC_ERRORS,
    "counter_repeated": NodeFault.COUNTER_ERRORS,
    "counter_skipped": NodeFault.COUNTER_ERRORS,
    "range": NodeFault.RANGE_ERRORS,
    "dlc": NodeFault.RANGE_ERRORS,
}


_FAULT_BIT = int(DriveStatus.FAULT)
#: what Node.plant_fault answers for a FAULT status without a fault code
UNKNOWN_PLANT_FAULT = 255


def fault_of_plant(code: int) -> NodeFault:
    """The node's fault code for a plant's drive fault ``code`` (INTERNAL for one it lacks)."""
    try:
        return NodeFault(code) if code else NodeFault.INTERNAL
    except ValueError:
        return NodeFault.INTERNAL


@dataclass(frozen=True)
class NodeConfig:
    """Tolerances of an emulated node, as a real drive's parameters would set them."""

    max_rejects_in_row: int = 3  # consecutive bad command frames before the node faults
    command_timeout_s: float = 0.050  # no valid command for this long while enabled -> fault
    heartbeat: bool = True


class CommandWatch:
    """Counts a node's rejected command frames in a row and watches the command timeout."""

    def __init__(self, config: NodeConfig) -> None:
        self.config = config
        self.in_row = 0
        self.last_kind = ""
        self.last_ok_s: float | None = None

    def ok(self, t_s: float) -> None:
        self.in_row = 0
        self.last_ok_s = t_s

    def reject(self, kind: str) -> NodeFault | None:
        """Count one rejection; the fault to raise once there were too many in a row."""
        self.in_row += 1
        self.last_kind = kind
        if self.in_row >= self.config.max_rejects_in_row:
            return REJECT_FAULTS.get(kind, NodeFault.COUNTER_ERRORS)
        return None

    def timed_out(self, t_s: float) -> bool:
        return self.last_ok_s is not None and t_s - self.last_ok_s > self.config.command_timeout_s


class Node:
    """Base class: ``role`` is the role prefix of the node (``left.handle_x``, ``safety``)."""

    #: DBC node name (for logs), set by the subclass
    name: str = "node"

    def __init__(
        self, role: str, plant: Plant, binding: Binding, config: NodeConfig | None = None
    ) -> None:
        self.role = role
        self.plant = plant
        self.binding = binding
        self.config = config or NodeConfig()
        self.node_state = NodeState.BOOT
        self.fault_code = NodeFault.NONE
        #: an injected fault's end: FaultReset does not clear the fault before it (a broken
        #: drive, not a tripped one); -inf: the next FaultReset clears it
        self.fault_until_s = -math.inf
        self.rejects: Counter[str] = Counter()
        self.protocol_ok = True
        major, minor, _ = binding.codec.protocol_version
        self.protocol = (major, minor)

    # -- what the host asks ---------------------------------------------------------------
    def rx_prefixes(self) -> list[str]:
        """Role prefixes this node consumes."""
        return []

    def tx_prefixes(self) -> list[str]:
        """Role prefixes this node produces (each message is sent at its cycle time)."""
        out = [f"{self.heartbeat_prefix}"] if self.config.heartbeat else []
        return out

    @property
    def heartbeat_prefix(self) -> str:
        return f"{self.role}.heartbeat"

    def on_rx(self, message: str, roles: dict[str, float], t_s: float) -> None:
        """A valid frame of a message holding some of this node's rx roles."""

    def on_reject(self, message: str, kind: str, t_s: float) -> None:
        """A frame of one of this node's rx messages was rejected (``kind`` as in RxStats)."""
        self.rejects[kind] += 1

    def update(self, t_s: float, dt_s: float) -> None:
        """Once per host step, before the plant steps: act on commands."""
        if self.node_state == NodeState.BOOT:
            self.node_state = NodeState.OPERATIONAL

    def tx(self, prefix: str, t_s: float) -> dict[str, float]:
        """Role values for the messages under ``prefix`` (after the plant stepped)."""
        if prefix == self.heartbeat_prefix:
            p = self.heartbeat_prefix
            return {
                f"{p}.state": int(self.node_state),
                f"{p}.fault": int(self.fault_code),
                f"{p}.protocol_major": min(self.protocol[0], 15),
                f"{p}.protocol_minor": min(self.protocol[1], 15),
            }
        return {}

    def plant_fault(self, axis: str) -> int:
        """The plant's fault code for ``axis``, 0 for none: ``plant.fault`` where the plant has
        it (the cheap check of every step), else from a whole reading (an older Plant)."""
        plant = self.plant
        try:
            fault = plant.fault
        except AttributeError:
            r = plant.read(axis)
            if not int(r.status) & _FAULT_BIT:
                return 0
            return int(r.fault_code) or UNKNOWN_PLANT_FAULT
        return int(fault(axis))

    def inject_fault(self, code: NodeFault, t_s: float, for_s: float | None = None) -> None:
        """Put the node in FAULT with ``code`` (a scenario's ``drive_fault``); ``for_s``: no
        FaultReset clears it for that long. Nodes that can fault override this."""
        raise NotImplementedError(f"{self.name} ({self.role}) has no fault state to inject")

    def _hold_fault(self, t_s: float, for_s: float | None) -> None:
        self.fault_until_s = t_s + for_s if for_s is not None else -math.inf

    def _resettable(self, t_s: float) -> bool:
        """Whether a FaultReset now clears the fault (not during an injected fault's for_s)."""
        if t_s < self.fault_until_s:
            log.info("%s: FaultReset refused, the injected fault lasts until t=%.3f s",
                     self.name, self.fault_until_s)  # fmt: skip
            return False
        return True

    def set_protocol_ok(self, ok: bool) -> None:
        self.protocol_ok = ok

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.role!r}, fault={self.fault_code.name})"

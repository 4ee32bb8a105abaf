"""Emulated nodes: the bench's stand-ins for the machine's drives, sensors and safety node.

They speak only the protocol (through a :class:`~bench.canbus.binding.Binding`) and drive the
plant only through :class:`bench.plant.api.Plant`, on bench time::

    with NodeHost(open_bus("virtual:x"), plant) as host:
        host.run(1.0)
"""

from __future__ import annotations

from bench.canbus.clock import BenchClock
from bench.nodes.base import Node, NodeConfig
from bench.nodes.drive import DriveNode
from bench.nodes.force import ForceSensorNode
from bench.nodes.host import NodeHost, default_nodes
from bench.nodes.safety import SafetyNode
from bench.nodes.setup import SetupNode
from bench.nodes.stepper import StepperNode
from bench.protocol import DriveCommand, DriveState, NodeFault, NodeState

__all__ = [
    "BenchClock",
    "DriveCommand",
    "DriveNode",
    "DriveState",
    "NodeFault",
    "ForceSensorNode",
    "Node",
    "NodeConfig",
    "NodeHost",
    "NodeState",
    "SafetyNode",
    "SetupNode",
    "StepperNode",
    "default_nodes",
]

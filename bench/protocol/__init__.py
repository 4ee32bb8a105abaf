"""The protocol layer: the DBC's messages and value tables, as the rest of the bench sees them.

Every enumerated value of the protocol is a class of :mod:`bench.protocol.enums`, generated from
the shipped DBC's value tables (``python -m bench.protocol.generate``).
"""

from __future__ import annotations

from bench.protocol.enums import (
    DBC_TABLES,
    Command,
    DriveCommand,
    DriveState,
    FaultCode,
    ForceStatus,
    Mode,
    NodeFault,
    NodeState,
    Reject,
    SafetyReason,
    SafetyState,
    SetupCommand,
    SetupState,
    State,
    StepperCommand,
    StepperState,
)

__all__ = [
    "DBC_TABLES",
    "Command",
    "DriveCommand",
    "DriveState",
    "FaultCode",
    "ForceStatus",
    "Mode",
    "NodeFault",
    "NodeState",
    "Reject",
    "SafetyReason",
    "SafetyState",
    "SetupCommand",
    "SetupState",
    "State",
    "StepperCommand",
    "StepperState",
]

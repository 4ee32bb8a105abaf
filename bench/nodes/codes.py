"""Enumerated values the emulated nodes send and act on.

They are the value tables (``VAL_``) of assets/trainer.dbc, written out so the node code reads
as words; ``tests/nodes/test_nodes_codes.py`` checks every one against the DBC.
"""

from __future__ import annotations

import enum


class DriveCommand(enum.IntEnum):
    """Setpoint ``Command``: the CiA 402 controlword commands."""

    DISABLE_VOLTAGE = 0
    SHUTDOWN = 1
    SWITCH_ON = 2
    ENABLE_OPERATION = 3
    QUICK_STOP = 4
    FAULT_RESET = 5
    DISABLE_OPERATION = 6


class DriveState(enum.IntEnum):
    """Status ``State``: the CiA 402 statusword states."""

    NOT_READY_TO_SWITCH_ON = 0
    SWITCH_ON_DISABLED = 1
    READY_TO_SWITCH_ON = 2
    SWITCHED_ON = 3
    OPERATION_ENABLED = 4
    QUICK_STOP_ACTIVE = 5
    FAULT_REACTION_ACTIVE = 6
    FAULT = 7


class FaultCode(enum.IntEnum):
    """Drive and stepper fault codes; 1-4 are the plant's :class:`~bench.plant.api.DriveFault`."""

    NONE = 0
    INVALID_COMMAND = 1
    FOLLOWING_ERROR = 2
    OVERLOAD = 3
    ESTOP = 4
    COMM_TIMEOUT = 5
    CRC_ERRORS = 6
    COUNTER_ERRORS = 7
    RANGE_ERRORS = 8
    PROTOCOL_MISMATCH = 9
    INTERNAL = 15


class NodeState(enum.IntEnum):
    """Heartbeat ``NodeState`` (CANopen NMT style)."""

    BOOT = 0
    STOPPED = 4
    OPERATIONAL = 5
    PRE_OPERATIONAL = 127


class StepperCommand(enum.IntEnum):
    DISABLE = 0
    ENABLE = 1
    STOP = 2
    FAULT_RESET = 3


class StepperState(enum.IntEnum):
    DISABLED = 0
    HOLDING = 1
    MOVING = 2
    FAULT = 3


class SetupCommand(enum.IntEnum):
    STOP = 0
    MOVE = 1
    FAULT_RESET = 2


class SetupState(enum.IntEnum):
    IDLE = 0
    MOVING = 1
    IN_POSITION = 2
    FAULT = 3


class ForceStatus(enum.IntEnum):
    OK = 0
    OVER_RANGE = 1
    FAULT = 2


class SafetyState(enum.IntEnum):
    NORMAL = 0
    ESTOP = 1
    RESET_REQUIRED = 2
    FAULT = 3


class SafetyReason(enum.IntEnum):
    NONE = 0
    BUTTON = 1
    CONTROLLER_TIMEOUT = 2
    HMI_REQUEST = 3
    INTERNAL = 4


class SessionCommand(enum.IntEnum):
    """``Hmi_SessionCommand.Command`` (the reference controller's HMI commands)."""

    NONE = 0
    SETUP = 1
    START = 2
    STOP = 3
    RESET = 4


#: (message, signal) of the shipped DBC whose value table each enum is
DBC_TABLES: dict[type[enum.IntEnum], tuple[str, str]] = {
    DriveCommand: ("LeftHandleX_Setpoint", "Command"),
    DriveState: ("LeftHandleX_Status", "State"),
    FaultCode: ("LeftHandleX_Status", "FaultCode"),
    NodeState: ("LeftHandleX_Heartbeat", "NodeState"),
    StepperCommand: ("TailStepper_Command", "Command"),
    StepperState: ("TailStepper_Status", "State"),
    SetupCommand: ("Setup_Command", "Command"),
    SetupState: ("Setup_Status", "State"),
    ForceStatus: ("LeftHandleForce", "Status"),
    SafetyState: ("Safety_Status", "SafetyState"),
    SafetyReason: ("Safety_Status", "Reason"),
    SessionCommand: ("Hmi_SessionCommand", "Command"),
}

"""What one scenario run did, as plain arrays (the input of the oracles), built while it runs
and kept on disk so it can be judged again.

- :mod:`.model`: the record's dataclasses (:class:`RunRecord` and its parts), event kinds, limits;
- :mod:`.builder`: :class:`RecordBuilder`, filled by the runner as the run goes;
- :mod:`.io`: ``NAME.npz`` + ``NAME.json`` (``RunRecord.save`` / ``RunRecord.load``).
"""

from __future__ import annotations

from bench.device.axes import SERVO_AXES, SIDES
from bench.scenario.record.builder import (
    RecordBuilder,
    SideSample,
    TailSample,
    force_cap_events,
    handle_speed_from_pose,
)
from bench.scenario.record.model import (
    BUS_FAULT_END,
    BUS_FAULT_START,
    DRIVE_FAULT,
    ESTOP_PRESS,
    ESTOP_RELEASE,
    EVENT_KINDS,
    FORCE_CAP_EXCEEDED,
    HEARTBEAT_LOSS_END,
    HEARTBEAT_LOSS_START,
    HMI_COMMAND,
    JOINTS,
    SETUP_AXES,
    SETUP_TARGETS,
    BoolArray,
    CommandSeries,
    Event,
    FloatArray,
    IntArray,
    Limits,
    Refusal,
    Rejection,
    Reply,
    RunRecord,
    SetupRecord,
    SideRecord,
    TailRecord,
    Timeline,
    ranges_array,
)

__all__ = [
    "BUS_FAULT_END",
    "BUS_FAULT_START",
    "DRIVE_FAULT",
    "ESTOP_PRESS",
    "ESTOP_RELEASE",
    "EVENT_KINDS",
    "FORCE_CAP_EXCEEDED",
    "HEARTBEAT_LOSS_END",
    "HEARTBEAT_LOSS_START",
    "HMI_COMMAND",
    "JOINTS",
    "SERVO_AXES",
    "SETUP_AXES",
    "SETUP_TARGETS",
    "SIDES",
    "BoolArray",
    "CommandSeries",
    "Event",
    "FloatArray",
    "IntArray",
    "Limits",
    "RecordBuilder",
    "Refusal",
    "Rejection",
    "Reply",
    "RunRecord",
    "SetupRecord",
    "SideRecord",
    "SideSample",
    "TailRecord",
    "TailSample",
    "Timeline",
    "force_cap_events",
    "handle_speed_from_pose",
    "ranges_array",
]

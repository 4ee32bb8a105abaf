"""``inject``: one event, at once: the e-stop button, a heartbeat loss, a CAN-layer fault, or a
drive fault. Each is recorded as an event, which the reaction checks time from."""

from __future__ import annotations

import difflib
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, ClassVar

from bench.canbus import FaultSpec
from bench.plant.api import ALL_AXES
from bench.scenario.model import Step
from bench.scenario.parsing import opt_float, si
from bench.scenario.steps import ParseContext, StepKind, register

if TYPE_CHECKING:
    from bench.scenario.runner import ScenarioRun
    from bench.yamlio import KeyPath

EVENTS = ("estop", "heartbeat_loss", "bus_fault", "drive_fault")
ESTOP_ACTIONS = ("press", "release")


@dataclass(frozen=True)
class InjectStep(Step):
    """Base of the injected events; ``event`` names which."""

    kind: ClassVar[str] = "inject"
    event: ClassVar[str] = ""


@dataclass(frozen=True)
class EstopStep(InjectStep):
    event: ClassVar[str] = "estop"
    action: str = "press"

    @property
    def pressed(self) -> bool:
        return self.action == "press"


@dataclass(frozen=True)
class HeartbeatLossStep(InjectStep):
    """The node's heartbeat stops for ``for_s`` (None: to the end of the run)."""

    event: ClassVar[str] = "heartbeat_loss"
    node: str = "HMI"
    for_s: float | None = None


@dataclass(frozen=True)
class BusFault:
    """A CAN-layer fault, shaped like ``bench.canbus.faults.FaultSpec`` (times in s)."""

    kind: str
    message: str | None = None
    node: str | None = None
    for_s: float | None = None
    delay_s: float = 0.0
    direction: str = "tx"
    copies: int = 1
    every: int = 1
    byte: int | None = None
    xor: int | None = None

    def fault_spec(self, start_s: float) -> FaultSpec:
        """The injector's fault for one that starts at bench time ``start_s``."""
        end = {} if self.for_s is None else {"end_s": start_s + self.for_s}
        return FaultSpec(
            kind=self.kind,
            message=self.message,
            node=self.node,
            start_s=start_s,
            direction=self.direction,
            delay_s=self.delay_s,
            copies=self.copies,
            every=self.every,
            byte=self.byte,
            xor=self.xor,
            **end,
        )


@dataclass(frozen=True)
class BusFaultStep(InjectStep):
    event: ClassVar[str] = "bus_fault"
    fault: BusFault = field(default_factory=lambda: BusFault("drop"))


@dataclass(frozen=True)
class DriveFaultStep(InjectStep):
    """The axis's node goes to FAULT; ``for_s``: no FaultReset clears it for that long (a
    broken drive; None: the first FaultReset does)."""

    event: ClassVar[str] = "drive_fault"
    axis: str = ""
    for_s: float | None = None


BUS_FAULT = {
    "type": "object",
    "additionalProperties": False,
    "description": "a CAN-layer fault",
    "required": ["kind"],
    "properties": {
        "kind": {
            "enum": [
                "drop",
                "delay",
                "duplicate",
                "corrupt",
                "freeze_counter",
                "bad_crc",
                "silence",
            ],
            "description": "fault kind (bench.canbus.faults.KINDS)",
        },
        "message": {
            "type": "string",
            "minLength": 1,
            "description": "a DBC message name (default: every message)",
        },
        "node": {
            "type": "string",
            "minLength": 1,
            "description": "a DBC node name (silence: every frame it sends)",
        },
        "for_s": {
            "type": "number",
            "exclusiveMinimum": 0,
            "description": "how long the fault lasts (default: to the end of the run)",
        },
        "delay_ms": {
            "type": "number",
            "exclusiveMinimum": 0,
            "description": "delay: how long frames are held back",
        },
        "direction": {
            "enum": ["tx", "rx"],
            "description": "tx: frames the bench's nodes send; rx: frames on their way to them",
        },
        "copies": {
            "type": "integer",
            "minimum": 1,
            "description": "duplicate: extra copies of each frame",
        },
        "every": {
            "type": "integer",
            "minimum": 1,
            "description": "apply to every n-th matching frame only",
        },
        "byte": {
            "type": "integer",
            "minimum": 0,
            "maximum": 7,
            "description": "corrupt: payload byte to alter",
        },
        "xor": {
            "type": "integer",
            "minimum": 1,
            "maximum": 255,
            "description": "corrupt/bad_crc: XOR mask",
        },
    },
}

SCHEMA = {
    "type": "object",
    "additionalProperties": False,
    "description": "inject one event: estop, heartbeat_loss (with for_s), bus_fault or drive_fault "
    "(with for_s)",
    "properties": {
        "estop": {"enum": list(ESTOP_ACTIONS), "description": "press or release the e-stop button"},
        "heartbeat_loss": {
            "type": "string",
            "minLength": 1,
            "description": "the node whose heartbeat stops: hmi or a DBC node name",
        },
        "for_s": {
            "type": "number",
            "exclusiveMinimum": 0,
            "description": "heartbeat_loss: how long (default: to the end of the run); "
            "drive_fault: how long no FaultReset clears it (default: the first one does)",
        },
        "bus_fault": {"$ref": "#/$defs/bus_fault"},
        "drive_fault": {"$ref": "#/$defs/axis"},
    },
    "minProperties": 1,
}


def parse(ctx: ParseContext, i: int, line: int | None, body: dict[str, Any], kp: KeyPath) -> Step:
    events = [k for k in body if k in EVENTS]
    if len(events) != 1:
        got = ", ".join(events) if events else "none"
        raise ctx.err(
            f"an inject step injects exactly one event ({', '.join(EVENTS)}); got {got}", *kp
        )
    event = events[0]
    if "for_s" in body and event not in ("heartbeat_loss", "drive_fault"):
        raise ctx.err(
            "for_s here only goes with heartbeat_loss and drive_fault (a bus_fault has its own "
            "for_s)",
            *kp,
            "for_s",
        )
    if event == "estop":
        return EstopStep(i, line, action=str(body["estop"]))
    if event == "heartbeat_loss":
        node = _node(ctx, str(body["heartbeat_loss"]), (*kp, "heartbeat_loss"))
        return HeartbeatLossStep(i, line, node=node, for_s=opt_float(body.get("for_s")))
    if event == "drive_fault":
        axis = str(body["drive_fault"])
        if axis not in ALL_AXES:  # the schema's enum says the same; this is the truth
            raise ctx.err(f"unknown axis '{axis}'", *kp, "drive_fault")
        return DriveFaultStep(i, line, axis=axis, for_s=opt_float(body.get("for_s")))
    return BusFaultStep(i, line, fault=_bus_fault(ctx, body["bus_fault"], (*kp, "bus_fault")))


def _names(ctx: ParseContext) -> tuple[list[str], list[str]] | None:
    codec = getattr(getattr(ctx, "binding", None), "codec", None)
    if codec is None:
        return None
    nodes = sorted({n for m in codec.messages for n in (*m.senders, *m.receivers)})
    return nodes, [m.name for m in codec.messages]


def _node(ctx: ParseContext, raw: str, kp: KeyPath) -> str:
    names = _names(ctx)
    if names is None:
        return "HMI" if raw.lower() == "hmi" else raw
    nodes = {n.lower(): n for n in names[0]}
    if raw.lower() in nodes:
        return nodes[raw.lower()]
    hint = difflib.get_close_matches(raw, list(nodes.values()), n=1, cutoff=0.6)
    sugg = f"; did you mean '{hint[0]}'?" if hint else ""
    raise ctx.err(f"unknown node '{raw}'{sugg} (DBC nodes: {', '.join(nodes.values())})", *kp)


def _bus_fault(ctx: ParseContext, body: dict[str, Any], kp: KeyPath) -> BusFault:
    kind = str(body["kind"])
    only = {
        "delay_ms": ("delay",),
        "copies": ("duplicate",),
        "byte": ("corrupt",),
        "xor": ("corrupt", "bad_crc"),
    }
    for key, kinds in only.items():
        if key in body and kind not in kinds:
            raise ctx.err(f"'{key}' only goes with kind {' or '.join(kinds)}", *kp, key)
    if kind == "delay" and "delay_ms" not in body:
        raise ctx.err("a delay fault needs delay_ms", *kp)
    if kind == "silence" and "node" not in body and "message" not in body:
        raise ctx.err("a silence fault needs the node (or message) to silence", *kp)
    names = _names(ctx)
    if names is not None:
        nodes, messages = names
        if "node" in body and body["node"] not in nodes:
            raise ctx.err(_unknown("node", body["node"], nodes), *kp, "node")
        if "message" in body and body["message"] not in messages:
            raise ctx.err(_unknown("message", body["message"], messages), *kp, "message")
    b = si(body)
    return BusFault(
        kind=kind,
        message=b.get("message"),
        node=b.get("node"),
        for_s=opt_float(b.get("for_s")),
        delay_s=float(b.get("delay_s", 0.0)),
        direction=str(b.get("direction", "tx")),
        copies=int(b.get("copies", 1)),
        every=int(b.get("every", 1)),
        byte=b.get("byte"),
        xor=b.get("xor"),
    )


def _unknown(what: str, value: str, names: list[str]) -> str:
    hint = difflib.get_close_matches(value, sorted(names), n=1, cutoff=0.6)
    sugg = f"; did you mean '{hint[0]}'?" if hint else ""
    return f"unknown {what} '{value}' in the DBC{sugg}"


def run(r: ScenarioRun, step: InjectStep) -> None:
    rig, b = r.rig, r.builder
    now = rig.now_s
    if isinstance(step, EstopStep):
        rig.set_estop(step.pressed)
        b.estop(now, step.pressed)
    elif isinstance(step, HeartbeatLossStep):
        message = rig.silence_heartbeat(step.node, step.for_s)
        b.heartbeat_loss(now, step.node, step.for_s, message=message)
    elif isinstance(step, BusFaultStep):
        rig.inject_bus_fault(step.fault.fault_spec(now))
        b.bus_fault(now, step.fault, **_about(rig, step.fault))
    elif isinstance(step, DriveFaultStep):
        rig.fault_drive(step.axis, for_s=step.for_s)
        device = "setup" if step.axis.startswith("setup.") else step.axis
        b.drive_fault(
            now, step.axis, status_message=rig.views.message(device, "status"), for_s=step.for_s
        )


def _about(rig: Any, fault: BusFault) -> dict[str, Any]:
    """What the reaction oracles need to know of a fault's frames: the message's role group
    (``status``, ``heartbeat``...) and device, or the silenced node's heartbeat message."""
    out: dict[str, Any] = {}
    view = rig.views.view(fault.message)
    if view is not None:
        out.update(group=view.group, device=view.device)
    if fault.node is not None:
        try:
            device = rig.views.device_of_node(fault.node)
            out["heartbeat"] = rig.views.message(device, "heartbeat")
            out["device"] = device
        except KeyError:
            pass
    return out


KIND = register(StepKind("inject", SCHEMA, parse, run, defs={"bus_fault": BUS_FAULT}))

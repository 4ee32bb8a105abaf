"""``hmi``: a console command (setup, start, stop, reset); the session's parameters go with start.

Values are SI in the scenario (speed scale, bend angle, resistance 0..1); the console turns them
into the protocol's units. A value the protocol cannot carry (beyond its DBC range) is refused
when the file is loaded, naming the signal.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, ClassVar

from bench.device.model import JointRanges, Range
from bench.protocol import Command, Mode
from bench.scenario.model import RangeOfMotion, Step
from bench.scenario.parsing import enum_value, opt_float, si
from bench.scenario.steps import ParseContext, StepKind, register

if TYPE_CHECKING:
    from bench.scenario.runner import ScenarioRun
    from bench.yamlio import KeyPath

SESSION_KEYS = ("mode", "speed", "repetitions", "rom_deg", "bend_deg", "hold_s", "resistance")
#: keys that only go with one mode
ONLY = {"bend_deg": Mode.LATERAL_BEND, "hold_s": Mode.LATERAL_BEND, "resistance": Mode.ACTIVE}
#: scenario key -> (console role of Hmi_SessionCommand, factor from the scenario's value)
PROTOCOL = {
    "speed": ("hmi.session.speed_percent", 100.0),
    "repetitions": ("hmi.session.repetitions", 1.0),
    "bend_deg": ("hmi.session.bend_angle", math.pi / 180.0),
    "hold_s": ("hmi.session.hold_time", 1.0),
    "resistance": ("hmi.session.resistance", 10.0),
}


@dataclass(frozen=True)
class HmiStep(Step):
    """An HMI session command; the session parameters only go with START."""

    kind: ClassVar[str] = "hmi"
    command: Command = Command.NONE
    mode: Mode | None = None
    speed: float | None = None
    repetitions: int | None = None
    rom: RangeOfMotion | None = None
    bend_rad: float | None = None
    hold_s: float | None = None
    resistance: float | None = None
    #: a START meant to be refused, its values not checked against the machine's ranges
    unchecked: bool = False


SCHEMA = {
    "type": "object",
    "additionalProperties": False,
    "description": "send an HMI command; mode and session parameters go with start",
    "required": ["command"],
    "properties": {
        "command": {
            "enum": ["setup", "start", "stop", "reset"],
            "description": "the HMI session command",
        },
        "mode": {
            "enum": [m.name.lower() for m in Mode],
            "description": "the training mode; none sends Mode 0 (START must then be refused)",
        },
        "speed": {
            "type": "number",
            "exclusiveMinimum": 0,
            "maximum": 2,
            "description": "speed scale of the crawl trajectory (1 = the paper's periods)",
        },
        "repetitions": {
            "type": "integer",
            "minimum": 1,
            "description": "crawl cycles before the session stops by itself",
        },
        "rom_deg": {
            "type": "object",
            "additionalProperties": False,
            "description": "per-patient range of motion, inside the machine's joint ranges",
            "properties": {
                "shoulder": {"$ref": "#/$defs/deg_range"},
                "elbow": {"$ref": "#/$defs/deg_range"},
                "wrist": {"$ref": "#/$defs/deg_range"},
            },
            "minProperties": 1,
        },
        "bend_deg": {"type": "number", "description": "lateral-bend target (lateral_bend mode)"},
        "hold_s": {
            "type": "number",
            "minimum": 0,
            "description": "hold time at the bend target (lateral_bend mode)",
        },
        "resistance": {
            "type": "number",
            "minimum": 0,
            "maximum": 1,
            "description": "resistance level 0..1 (active mode)",
        },
        "unchecked": {
            "type": "boolean",
            "description": "a START meant to be refused: rom_deg and bend_deg are not checked "
            "against the machine's ranges (only against what the DBC can carry)",
        },
    },
}


def parse(ctx: ParseContext, i: int, line: int | None, body: dict[str, Any], kp: KeyPath) -> Step:
    command = Command[str(body["command"]).upper()]
    mode = enum_value(Mode, body.get("mode"))
    unchecked = bool(body.get("unchecked", False))
    if command is not Command.START:
        for key in (*SESSION_KEYS, "unchecked"):
            if key in body:
                raise ctx.err(f"'{key}' only goes with command 'start'", *kp, key)
    for key, needed in ONLY.items():
        if key in body and mode is not needed:
            have = mode.name.lower() if mode is not None else "none"
            raise ctx.err(
                f"'{key}' only goes with mode '{needed.name.lower()}' (mode is {have})", *kp, key
            )
    rom = _rom(ctx, body["rom_deg"], (*kp, "rom_deg"), unchecked) if "rom_deg" in body else None
    b = si(body)
    bend = b.get("bend_rad")
    if bend is not None and not unchecked:
        r = ctx.device.machine.tail.bend_rad
        if not r.contains(bend):
            raise ctx.err(
                f"{body['bend_deg']} deg outside the tail's bend range "
                f"[{math.degrees(r.min):g}, {math.degrees(r.max):g}] deg",
                *kp,
                "bend_deg",
            )
    _check_protocol_range(ctx, body, kp)
    return HmiStep(
        i,
        line,
        command=command,
        mode=mode,
        speed=opt_float(b.get("speed")),
        repetitions=b.get("repetitions"),
        rom=rom,
        bend_rad=bend,
        hold_s=opt_float(b.get("hold_s")),
        resistance=opt_float(b.get("resistance")),
        unchecked=unchecked,
    )


def _check_protocol_range(ctx: ParseContext, body: dict[str, Any], kp: KeyPath) -> None:
    """A value the session command's signal cannot carry is refused, naming the signal."""
    binding = getattr(ctx, "binding", None)
    if binding is None:
        return
    for key, (role, factor) in PROTOCOL.items():
        if key not in body or not binding.has(role):
            continue
        msg, sig = binding.where(role)
        spec = binding.codec.spec(msg).signals[sig]
        raw = float(body[key]) * factor
        tol = 0.5 * spec.scale
        if not spec.minimum - tol <= raw <= spec.maximum + tol:
            lo, hi = spec.minimum / factor, spec.maximum / factor
            raise ctx.err(
                f"{body[key]} outside what {msg}.{sig} can carry ([{lo:g}, {hi:g}])", *kp, key
            )


def _rom(
    ctx: ParseContext, table: dict[str, list[float]], kp: KeyPath, unchecked: bool = False
) -> RangeOfMotion:
    machine = ctx.device.kinematics.joint_ranges_rad
    out: dict[str, Range] = {}
    for joint, (lo, hi) in table.items():
        if lo >= hi:
            raise ctx.err(f"range min {lo} >= max {hi}", *kp, joint)
        limit: Range = getattr(machine, joint)
        r = Range(math.radians(lo), math.radians(hi))
        inside = limit.contains(r.min, 1e-9) and limit.contains(r.max, 1e-9)
        if not inside and not unchecked:
            raise ctx.err(
                f"[{lo:g}, {hi:g}] deg outside the machine's {joint} range "
                f"[{math.degrees(limit.min):g}, {math.degrees(limit.max):g}] deg",
                *kp,
                joint,
            )
        out[joint] = r
    return RangeOfMotion(**out)


def joint_ranges(rom: RangeOfMotion, machine: JointRanges) -> JointRanges:
    """The session's range per joint: the ROM where given, else the machine's."""
    parts = []
    for given, mach in zip((rom.shoulder, rom.elbow, rom.wrist), machine.as_tuple(), strict=True):
        parts.append(given if given is not None else Range(mach.min, mach.max))
    return JointRanges(*parts)


def run(r: ScenarioRun, step: HmiStep) -> None:
    rom = joint_ranges(step.rom, r.s.device.arm.ranges) if step.rom else None
    if step.command is Command.START:
        if rom is not None:
            r.console.set_rom(rom)
        if not step.unchecked:  # a START meant to be refused predicts no session
            r.builder.set_rom(rom)
    sent = r.console.command(
        step.command,
        mode=step.mode,
        speed=step.speed,
        repetitions=step.repetitions,
        bend_rad=step.bend_rad,
        hold_s=step.hold_s,
        resistance=step.resistance,
    )
    r.on_command(sent, rom)


KIND = register(StepKind("hmi", SCHEMA, parse, run))

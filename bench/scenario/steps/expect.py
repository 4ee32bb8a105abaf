"""``expect``: what must hold within ``within_ms``: the controller's state, fault and mode, the
console's last refusal, or an axis position. Every field given must match."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, ClassVar

from bench.device.model import Device, Range
from bench.plant.api import ALL_AXES
from bench.protocol import FaultCode, Mode, Reject, State
from bench.scenario.model import Step
from bench.scenario.parsing import enum_value, si
from bench.scenario.steps import VERIFIES, ParseContext, StepKind, register, verifies

if TYPE_CHECKING:
    from bench.scenario.runner import ScenarioRun
    from bench.yamlio import KeyPath

ROTARY_AXES = ("left.handle_phi", "right.handle_phi", "tail.bend")


@dataclass(frozen=True)
class AxisTarget:
    """An axis position to expect, SI at the load (m for linear axes, rad for rotary ones)."""

    axis: str
    position: float
    tol: float


@dataclass(frozen=True)
class ExpectStep(Step):
    """What must hold within ``within_s``: the controller's state/fault/mode, the HMI's last
    refusal, an axis position; every field given must match (None: not checked)."""

    kind: ClassVar[str] = "expect"
    state: State | None = None
    fault: FaultCode | None = None
    mode: Mode | None = None
    reject: Reject | None = None
    position: AxisTarget | None = None
    within_s: float = 0.0


SCHEMA = {
    "type": "object",
    "additionalProperties": False,
    "description": "expect the controller's state, fault, mode, the last refusal, or an axis "
    "position",
    "properties": {
        "state": {"$ref": "#/$defs/state"},
        "fault": {"$ref": "#/$defs/fault"},
        "mode": {"$ref": "#/$defs/mode"},
        "reject": {"$ref": "#/$defs/reject"},
        "axis": {"$ref": "#/$defs/axis"},
        "position_mm": {
            "type": "number",
            "description": "a linear axis' position (mm), with tol_mm",
        },
        "tol_mm": {"type": "number", "exclusiveMinimum": 0},
        "position_deg": {
            "type": "number",
            "description": "a rotary axis' position (deg: handle_phi, tail.bend), with tol_deg",
        },
        "tol_deg": {"type": "number", "exclusiveMinimum": 0},
        "within_ms": {
            "type": "number",
            "minimum": 0,
            "description": "the expectation must hold within this time (default 0: now)",
        },
        "verifies": VERIFIES,
    },
    "minProperties": 1,
}


def parse(ctx: ParseContext, i: int, line: int | None, body: dict[str, Any], kp: KeyPath) -> Step:
    ids = verifies(ctx, body, kp)
    b = si(body)
    return ExpectStep(
        i,
        line,
        ids,
        state=enum_value(State, b.get("state")),
        fault=enum_value(FaultCode, b.get("fault")),
        mode=enum_value(Mode, b.get("mode")),
        reject=enum_value(Reject, b.get("reject")),
        position=_axis_target(ctx, body, kp),
        within_s=float(b.get("within_s", 0.0)),
    )


def _axis_target(ctx: ParseContext, body: dict[str, Any], kp: KeyPath) -> AxisTarget | None:
    keys = ("axis", "position_mm", "tol_mm", "position_deg", "tol_deg")
    given = [k for k in keys if k in body]
    if not given:
        return None
    if "axis" not in body:
        raise ctx.err(f"'{given[0]}' needs the axis it is about", *kp, given[0])
    axis = str(body["axis"])
    if axis not in ALL_AXES:
        raise ctx.err(f"unknown axis '{axis}'", *kp, "axis")
    rotary = axis in ROTARY_AXES
    unit, other = ("deg", "mm") if rotary else ("mm", "deg")
    for k in (f"position_{other}", f"tol_{other}"):
        if k in body:
            kind = "rotary" if rotary else "linear"
            raise ctx.err(f"{axis} is a {kind} axis: give position_{unit}, tol_{unit}", *kp, k)
    for k in (f"position_{unit}", f"tol_{unit}"):
        if k not in body:
            raise ctx.err(f"an axis expectation needs position_{unit} and tol_{unit}", *kp)
    scale = math.pi / 180.0 if rotary else 1e-3
    position = float(body[f"position_{unit}"]) * scale
    r = axis_range(ctx.device, axis)
    if not r.contains(position, 1e-12):
        lo, hi = r.min / scale, r.max / scale
        raise ctx.err(
            f"{body[f'position_{unit}']} {unit} outside the {axis} range [{lo:g}, {hi:g}] {unit}",
            *kp,
            f"position_{unit}",
        )
    return AxisTarget(axis, position, float(body[f"tol_{unit}"]) * scale)


def axis_range(device: Device, axis: str) -> Range:
    """The travel of a plant axis from the device description (SI)."""
    m = device.machine
    _, _, name = axis.partition(".")
    ranges: dict[str, Range] = {
        "handle_x": m.handle.travel_x_m,
        "handle_z": m.handle.travel_z_m,
        "handle_phi": m.handle.phi_rad,
        "bend": m.tail.bend_rad,
        "bed_lift": m.bed.lift_m,
        "support_height": m.abdominal_support.height_m,
        "support_fore_aft": m.abdominal_support.fore_aft_m,
    }
    return ranges[name]


def run(r: ScenarioRun, step: ExpectStep) -> None:
    rig = r.rig
    start = rig.now_s

    def problems() -> list[str]:
        out = []
        v = r.console.view
        st = r.state()
        if step.state is not None and st is not step.state:
            out.append(f"state {r.state_name()} (expected {step.state.name.lower()})")
        if step.fault is not None and v.fault != int(step.fault):
            out.append(f"fault code {r.fault_name(v.fault)} (expected {step.fault.name.lower()})")
        if step.mode is not None and v.mode != int(step.mode):
            out.append(f"mode {v.mode} (expected {step.mode.name.lower()})")
        if step.reject is not None:
            got = [x for x in r.builder.refusals if x.t_s >= start]  # answers to this step
            if not got:
                out.append(f"no refusal seen (expected {step.reject.name.lower()})")
            elif got[-1].reason != int(step.reject):
                out.append(
                    f"refusal {r.reject_name(got[-1].reason)} (expected {step.reject.name.lower()})"
                )
        if step.position is not None:
            p = step.position
            pos = rig.read(p.axis).position
            if abs(pos - p.position) > p.tol:
                out.append(f"{p.axis} at {pos:.6g} (expected {p.position:.6g} +/- {p.tol:g})")
        return out

    while True:
        bad = problems()
        if not bad or rig.now_s - start >= step.within_s:
            break
        rig.step()
    took_ms = (rig.now_s - start) * 1000.0
    name = f"expect.{step.index}"
    if bad:
        msg = f"after {took_ms:.0f} ms: " + "; ".join(bad)
        r.step_failed(name, msg, step.line, took_ms, step.within_s * 1000.0, "ms", step.verifies)
    r.step_passed(name, step.line, took_ms, step.within_s * 1000.0, "ms", step.verifies)


def blocks_s(step: ExpectStep) -> float:
    return step.within_s


KIND = register(StepKind("expect", SCHEMA, parse, run, blocks_s=blocks_s))

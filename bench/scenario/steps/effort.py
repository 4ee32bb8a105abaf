"""``effort``: the patient pulls the handle(s) with a force, ramped in and out."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, ClassVar

from bench.scenario.model import Step
from bench.scenario.steps import ParseContext, StepKind, register

if TYPE_CHECKING:
    from bench.scenario.runner import ScenarioRun
    from bench.yamlio import KeyPath


@dataclass(frozen=True)
class EffortStep(Step):
    """The patient pulls the handle(s) with ``force_N`` = (fx, fz) in the machine frame."""

    kind: ClassVar[str] = "effort"
    side: str = "both"
    force_N: tuple[float, float] = (0.0, 0.0)
    for_s: float = 0.0
    ramp_s: float = 0.0


SCHEMA = {
    "type": "object",
    "additionalProperties": False,
    "description": "apply patient effort on the handles",
    "required": ["side", "force_N", "for_s"],
    "properties": {
        "side": {"$ref": "#/$defs/side"},
        "force_N": {
            "type": "array",
            "items": {"type": "number"},
            "minItems": 2,
            "maxItems": 2,
            "description": "[fx, fz] the patient's pull on the grip, machine frame (N)",
        },
        "for_s": {
            "type": "number",
            "exclusiveMinimum": 0,
            "description": "how long the patient pulls",
        },
        "ramp_s": {"type": "number", "minimum": 0, "description": "rise time of the force"},
    },
}


def parse(ctx: ParseContext, i: int, line: int | None, body: dict[str, Any], kp: KeyPath) -> Step:
    fx, fz = body["force_N"]
    ramp = float(body.get("ramp_s", 0.0))
    if 2 * ramp > float(body["for_s"]):
        raise ctx.err(
            f"ramp_s {ramp:g} is more than half of for_s {body['for_s']:g}", *kp, "ramp_s"
        )
    return EffortStep(
        i,
        line,
        side=body["side"],
        force_N=(float(fx), float(fz)),
        for_s=float(body["for_s"]),
        ramp_s=ramp,
    )


def run(r: ScenarioRun, step: EffortStep) -> None:
    now = r.rig.now_s
    sides = ("left", "right") if step.side == "both" else (step.side,)
    for side in sides:
        r.rig.pull(side, step.force_N, now, now + step.for_s, step.ramp_s)


KIND = register(StepKind("effort", SCHEMA, parse, run))

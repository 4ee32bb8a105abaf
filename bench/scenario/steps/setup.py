"""``setup``: the setup-axis targets for the next SETUP command (sent to the console at once)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, ClassVar

from bench.scenario.model import Step
from bench.scenario.steps import ParseContext, StepKind, register

if TYPE_CHECKING:
    from bench.scenario.runner import ScenarioRun
    from bench.yamlio import KeyPath


@dataclass(frozen=True)
class SetupStep(Step):
    """Setup-axis targets for the next SETUP command (None: the device default)."""

    kind: ClassVar[str] = "setup"
    support_height_m: float | None = None
    support_fore_aft_m: float | None = None
    bed_lift_m: float | None = None

    def targets(self) -> dict[str, float]:
        given = {
            "bed_lift": self.bed_lift_m,
            "support_height": self.support_height_m,
            "support_fore_aft": self.support_fore_aft_m,
        }
        return {k: v for k, v in given.items() if v is not None}


SCHEMA = {
    "type": "object",
    "additionalProperties": False,
    "description": "setup-axis targets for the next SETUP command; keys left out keep the device "
    "defaults",
    "properties": {
        "support_height_m": {
            "type": "number",
            "description": "abdominal support height (m), inside the device's range",
        },
        "support_fore_aft_m": {
            "type": "number",
            "description": "abdominal support fore-aft position (m), inside the device's range",
        },
        "bed_lift_m": {
            "type": "number",
            "description": "bed frame height (m), inside the device's range",
        },
    },
}


def parse(ctx: ParseContext, i: int, line: int | None, body: dict[str, Any], kp: KeyPath) -> Step:
    m = ctx.device.machine
    ranges = {
        "support_height_m": m.abdominal_support.height_m,
        "support_fore_aft_m": m.abdominal_support.fore_aft_m,
        "bed_lift_m": m.bed.lift_m,
    }
    for key, value in body.items():
        r = ranges[key]
        if not r.contains(float(value)):
            raise ctx.err(f"{value} outside the device's range [{r.min:g}, {r.max:g}] m", *kp, key)
    values = {k: float(v) for k, v in body.items()}
    return SetupStep(i, line, (), **values)


def run(r: ScenarioRun, step: SetupStep) -> None:
    targets = step.targets()
    r.console.set_setup(**targets)  # sent at once: no SETUP command can overtake it
    r.builder.setup_targets(r.rig.now_s, targets)


KIND = register(StepKind("setup", SCHEMA, parse, run))

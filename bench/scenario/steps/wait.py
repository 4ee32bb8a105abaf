"""``wait``: for a time (``for_s``), or until a condition holds (``until``, ``timeout_s``).

Conditions: a controller state (``ready``), ``cycles >= N`` (the controller's completed crawl
cycles), or ``injections_ended`` (every injected fault with a duration is over, so a following
RESET does not race the fault it should clear).
"""

from __future__ import annotations

import difflib
import re
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, ClassVar

from bench.errors import BenchTimeout
from bench.protocol import State
from bench.scenario.model import Step
from bench.scenario.parsing import opt_float
from bench.scenario.steps import VERIFIES, ParseContext, StepKind, register, verifies

if TYPE_CHECKING:
    from bench.scenario.runner import ScenarioRun
    from bench.yamlio import KeyPath

CYCLES_RE = re.compile(r"^cycles\s*>=\s*(\d+)$")
INJECTIONS_ENDED = "injections_ended"


@dataclass(frozen=True)
class Until:
    """A wait condition: a controller state, a number of completed crawl cycles, or the end of
    every injected fault."""

    state: State | None = None
    cycles: int | None = None
    injections_ended: bool = False

    def __str__(self) -> str:
        if self.state is not None:
            return self.state.name.lower()
        if self.injections_ended:
            return INJECTIONS_ENDED
        return f"cycles >= {self.cycles}"


@dataclass(frozen=True)
class WaitStep(Step):
    """Wait ``for_s`` of bench time, or ``until`` a condition holds (at most ``timeout_s``;
    None: the scenario's ``timeout_s``)."""

    kind: ClassVar[str] = "wait"
    for_s: float | None = None
    until: Until | None = None
    timeout_s: float | None = None


SCHEMA = {
    "type": "object",
    "additionalProperties": False,
    "description": "wait for a time (for_s) or a condition (until, timeout_s)",
    "properties": {
        "for_s": {
            "type": "number",
            "exclusiveMinimum": 0,
            "description": "wait this long (bench time)",
        },
        "until": {
            "type": "string",
            "minLength": 1,
            "examples": [*(s.name.lower() for s in State), "cycles >= 1", INJECTIONS_ENDED],
            "description": "a state name, 'cycles >= N', or 'injections_ended'",
        },
        "timeout_s": {
            "type": "number",
            "exclusiveMinimum": 0,
            "description": "give up waiting for 'until' after this long "
            "(default: the scenario's timeout_s)",
        },
        "verifies": VERIFIES,
    },
    "minProperties": 1,
}


def parse(ctx: ParseContext, i: int, line: int | None, body: dict[str, Any], kp: KeyPath) -> Step:
    ids = verifies(ctx, body, kp)
    if ("for_s" in body) == ("until" in body):
        raise ctx.err("give either for_s or until (with an optional timeout_s)", *kp)
    if "timeout_s" in body and "until" not in body:
        raise ctx.err("timeout_s only goes with until", *kp, "timeout_s")
    if "for_s" in body:
        return WaitStep(i, line, ids, for_s=float(body["for_s"]))
    until = parse_until(ctx, str(body["until"]), (*kp, "until"))
    return WaitStep(i, line, ids, until=until, timeout_s=opt_float(body.get("timeout_s")))


def parse_until(ctx: ParseContext, text: str, kp: KeyPath) -> Until:
    t = text.strip()
    m = CYCLES_RE.match(t)
    if m:
        n = int(m.group(1))
        if n < 1:
            raise ctx.err("cycles >= N needs N >= 1", *kp)
        return Until(cycles=n)
    if t == INJECTIONS_ENDED:
        return Until(injections_ended=True)
    states = [s.name.lower() for s in State]
    if t in states:
        return Until(state=State[t.upper()])
    hint = difflib.get_close_matches(t, [*states, "cycles >= 1", INJECTIONS_ENDED], n=1, cutoff=0.6)
    sugg = f"; did you mean '{hint[0]}'?" if hint else ""
    raise ctx.err(
        f"unknown condition '{t}'{sugg} (a state: {', '.join(states)}; 'cycles >= N'; or "
        f"'{INJECTIONS_ENDED}')",
        *kp,
    )


def run(r: ScenarioRun, step: WaitStep) -> None:
    rig = r.rig
    if step.until is None:
        rig.run_for(step.for_s or 0.0)
        return
    until = step.until
    timeout = step.timeout_s if step.timeout_s is not None else r.s.timeout_s - rig.now_s

    def reached() -> bool:
        if until.state is not None:
            return r.state() is until.state
        if until.injections_ended:
            return rig.injections_over()
        return r.console.view.cycle_count >= (until.cycles or 0)

    try:
        rig.run_until(reached, max(timeout, 0.0), str(until))
    except BenchTimeout:
        msg = (
            f"wait until {until}: not reached within {timeout:g} s "
            f"(controller state {r.state_name()})"
        )
        r.step_failed(f"wait.{step.index}", msg, step.line, requirements=step.verifies)
    if step.verifies:
        r.step_passed(f"wait.{step.index}", step.line, requirements=step.verifies)


def blocks_s(step: WaitStep) -> float:
    return step.for_s or 0.0


KIND = register(StepKind("wait", SCHEMA, parse, run, blocks_s=blocks_s))

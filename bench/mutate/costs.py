"""How long a scenario takes: the order scenarios run in, and each one's wall-clock budget.

Before the control run the cost is a guess, from a previous report (``bench run`` or
``bench mutate`` output) when one is given, else from the scenario's own steps; after it, the
control run's measured wall time is the cost. Mutants run their scenarios cheapest first, so a
mutant that any scenario kills is usually killed by a short one.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

#: a scenario's wall-clock budget: FACTOR x the reference's time + FLOOR_S
BUDGET_FACTOR = 3.0
BUDGET_FLOOR_S = 20.0


def from_report(path: str | Path) -> dict[str, float]:
    """Scenario id -> wall time (s) from a report directory or report.json (sim time where a
    wall time is missing)."""
    from bench.report import read_report

    out = {}
    for r in read_report(path).results:
        out[r.name] = r.wall_time_s if r.wall_time_s > 0 else r.sim_time_s
    return out


def from_steps(scenario: Any) -> float:
    """A guess in seconds of bench time: the waits' durations, half of each open wait's
    timeout, and a few seconds to boot."""
    total = 2.0
    for step in scenario.steps:
        for_s = getattr(step, "for_s", None)
        if isinstance(for_s, int | float):
            total += float(for_s)
        if getattr(step, "until", None) is not None:
            limit = getattr(step, "timeout_s", None)
            total += 0.5 * float(limit if limit is not None else scenario.timeout_s)
        within = getattr(step, "within_s", None)
        if isinstance(within, int | float):
            total += float(within)
    return total


def estimate(scenarios: list[Any], previous: Mapping[str, float] | None = None) -> list[float]:
    prev = previous or {}
    return [prev.get(s.full_id, from_steps(s)) for s in scenarios]


def budget(
    control_wall_s: float, factor: float = BUDGET_FACTOR, floor_s: float = BUDGET_FLOOR_S
) -> float:
    return factor * control_wall_s + floor_s

"""Scenario costs: a guess from the steps or a previous report orders the control run; the
control run's time sets each scenario's wall-clock budget."""

from __future__ import annotations

from pathlib import Path

from bench.mutate import costs
from bench.report import ReportWriter
from bench.report.results import ScenarioResult
from bench.scenario import validate_paths

RUNS = Path(__file__).resolve().parents[1] / "scenario" / "runs"


def test_the_guess_from_the_steps_ranks_a_longer_scenario_higher() -> None:
    v = validate_paths([str(RUNS / "short_estop.yaml"), str(RUNS / "short_sync.yaml")])
    by_id = {s.full_id: costs.from_steps(s) for s in v.scenarios}
    # short_estop waits 4 + 0.5 s, short_sync 4 s and then until ready (up to 10 s)
    assert by_id["short_sync"] > by_id["short_estop"] > 4.5


def test_a_previous_report_gives_the_costs(tmp_path: Path) -> None:
    v = validate_paths([str(RUNS / "short_estop.yaml"), str(RUNS / "short_sync.yaml")])
    writer = ReportWriter(tmp_path)
    for s, wall in zip(v.scenarios, (7.5, 2.5), strict=True):
        writer.add(ScenarioResult.of(s, sim_time_s=9.0, wall_time_s=wall), None)
    writer.close()
    previous = costs.from_report(tmp_path)
    assert costs.estimate(list(v.scenarios), previous) == [7.5, 2.5]


def test_the_budget_is_a_multiple_of_the_reference_time_plus_a_floor() -> None:
    assert costs.budget(10.0) == costs.BUDGET_FACTOR * 10.0 + costs.BUDGET_FLOOR_S
    assert costs.budget(2.0, factor=2.0, floor_s=1.0) == 5.0

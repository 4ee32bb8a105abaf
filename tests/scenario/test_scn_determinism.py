"""Same scenario and seed twice on the virtual clock: identical checks and an identical CAN log."""

from __future__ import annotations

from pathlib import Path

from bench.scenario import load_scenario
from bench.scenario.runner import ScenarioRun

SCENARIO = Path(__file__).parent / "runs" / "short_estop.yaml"


def test_the_same_scenario_and_seed_give_the_same_checks_and_can_log(tmp_path: Path) -> None:
    [scenario] = load_scenario(SCENARIO)
    outs = [ScenarioRun(scenario, seed=3, report_dir=tmp_path / n).run() for n in ("a", "b")]
    a, b = (o.result for o in outs)
    assert a.passed and b.passed
    assert [c.to_dict() for c in a.checks] == [c.to_dict() for c in b.checks]
    assert (a.sim_time_s, a.frames) == (b.sim_time_s, b.frames)
    logs = [o.log_path for o in outs]
    assert all(p is not None and p.is_file() for p in logs)
    la, lb = (p.read_bytes() for p in logs)  # type: ignore[union-attr]
    print(f"\n{a.frames} frames, logs identical: {la == lb} ({len(la)} bytes)")
    assert la.count(b"\n") > 1000
    assert la == lb

"""On the wall clock the bench judges itself first: a run it could not keep in time ends in an
error naming the host (not a verdict on the firmware), and a run it kept says so."""

from __future__ import annotations

import time
from pathlib import Path

import pytest

from bench.rig import BenchRig
from bench.scenario.loader import load_scenario
from bench.scenario.runner import ScenarioRun

SHORT = Path(__file__).parent / "runs" / "short_estop.yaml"


def _run(tmp_path: Path, stall_at_s: float | None) -> object:
    [scenario] = load_scenario(SHORT)
    runner = ScenarioRun(scenario, clock="realtime", report_dir=tmp_path)
    instrument = runner._instrument

    def with_stall(rig: BenchRig) -> None:
        instrument(rig)
        stalled: list[bool] = []

        def stall(r: BenchRig) -> None:  # the host takes the bench's core away for 200 ms
            if stall_at_s is not None and not stalled and r.now_s >= stall_at_s:
                stalled.append(True)
                time.sleep(0.2)

        rig.observers.append(stall)

    runner._instrument = with_stall  # type: ignore[method-assign]
    return runner.run().result


@pytest.mark.realtime
def test_a_run_the_bench_could_not_keep_in_time_ends_in_an_error_naming_the_host(
    tmp_path: Path,
) -> None:
    res = _run(tmp_path, stall_at_s=2.0)
    assert res.ended.value == "error" and not res.passed  # type: ignore[attr-defined]
    assert "behind the wall clock at t=2.0" in res.error, res.error  # type: ignore[attr-defined]
    assert "the host was too busy for a realtime run" in res.error  # type: ignore[attr-defined]
    late = next(c for c in res.checks if c.name == "wall_clock")  # type: ignore[attr-defined]
    assert not late.passed and late.value >= 150 and late.limit == 45
    assert list(tmp_path.glob("*.log")), "the CAN log is kept"

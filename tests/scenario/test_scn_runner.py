"""The runner keeps what it recorded when a run is interrupted or the bench fails, and says how
the run ended; `bench run` exit codes: 0 passed, 1 a check failed, 2 invalid input."""

from __future__ import annotations

import json
from pathlib import Path

import can
import pytest

from bench.cli import main
from bench.report.results import Ending
from bench.scenario import load_scenario
from bench.scenario.runner import ScenarioRun

RUNS = Path(__file__).parent / "runs"
BROKEN = Path(__file__).parent / "broken"


def _stop_at(t_stop: float, exc: BaseException):  # type: ignore[no-untyped-def]
    def progress(t: float, _limit: float) -> None:
        if t >= t_stop:
            raise exc

    return progress


@pytest.mark.parametrize(
    ("exc", "ending", "fragment"),
    [
        (KeyboardInterrupt(), Ending.INTERRUPTED, "interrupted (Ctrl-C)"),
        (RuntimeError("the plant broke"), Ending.ERROR, "RuntimeError: the plant broke"),
    ],
)
def test_an_aborted_run_keeps_its_log_and_says_how_it_ended(
    tmp_path: Path, exc: BaseException, ending: Ending, fragment: str
) -> None:
    [scenario] = load_scenario(RUNS / "short_estop.yaml")
    out = ScenarioRun(scenario, report_dir=tmp_path, progress=_stop_at(2.0, exc)).run()
    r = out.result
    assert r.ended is ending and fragment in r.error
    assert not r.passed
    assert 1.9 < r.sim_time_s < 2.1
    assert out.log_path is not None
    frames = list(can.LogReader(str(out.log_path)))
    assert len(frames) > 1000, "the CAN log holds every frame up to the abort"
    assert any(p.suffix == ".npz" for p in out.files), "the run record is saved"
    assert r.checks, "what was recorded is still judged"


def test_bench_run_exit_codes(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    broken = next(BROKEN.glob("*.yaml"))
    assert main(["run", str(broken), "--report", str(tmp_path / "a")]) == 2
    assert f"{broken}:" in capsys.readouterr().err
    rc = main(["run", str(RUNS / "short_estop.yaml"), "--firmware", "faulty:ignores_estop",
               "--report", str(tmp_path / "b"), "-q"])  # fmt: skip
    out = capsys.readouterr().out
    assert rc == 1
    assert "FAIL short_estop" in out and "short_estop.yaml:" in out
    report = json.loads((tmp_path / "b" / "report.json").read_text())
    assert report["finished"] is True
    assert report["scenarios"][0]["passed"] is False
    assert (tmp_path / "b" / "junit.xml").is_file()
    assert list((tmp_path / "b").glob("*.png")), "plots are written"


REFUSAL = """\
name: refusal
description: START before SETUP is refused with not_set_up.
steps:
  - hmi: {command: start, mode: passive_sync}
  - expect: {reject: EXPECTED, within_ms: 100}
checks:
  - final_state: {state: idle, fault: none}
"""


@pytest.mark.parametrize(
    ("expected", "passed", "fragment"),
    [
        ("not_set_up", True, ""),
        ("fault_active", False, "refusal not_set_up (expected fault_active)"),
    ],
)
def test_expect_reject_names_the_refusal_seen(
    tmp_path: Path, expected: str, passed: bool, fragment: str
) -> None:
    path = tmp_path / "refusal.yaml"
    path.write_text(REFUSAL.replace("EXPECTED", expected))
    [scenario] = load_scenario(path)
    result = ScenarioRun(scenario).run().result
    [expect] = [c for c in result.checks if c.name.startswith("expect.")]
    assert expect.passed is passed, expect.describe()
    assert fragment in expect.describe()
    assert expect.line == 5

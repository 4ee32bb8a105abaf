"""``bench show DIR`` prints the summary table and exits 0 / 1 / 2."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from bench.cli import EXIT_FAILED, EXIT_INVALID, EXIT_OK, main
from bench.report import CheckResult, Ending, ScenarioResult, write_report_json
from bench.report.plots import plot_handle_path, plot_joints
from bench.report.results import SideSeries, Timeseries

OK = ScenarioResult(
    name="passive_sync",
    checks=(CheckResult("ik_consistency", 1.2, 3.0, "deg", True, line=25),),
    sim_time_s=52.0,
    wall_time_s=3.25,
    frames=4242,
    bus_load_pct=21.5,
    seed=7,
    path="scenarios/passive_sync.yaml",
)
BAD = ScenarioResult(
    name="force_cap",
    checks=(
        CheckResult("reaction.force_cap", 140.0, 100.0, "ms", False, line=20),
        CheckResult("final_state", None, None, "", True, line=21),
    ),
    path="scenarios/force_cap.yaml",
)
INTERRUPTED = ScenarioResult(name="lateral_bend", ended=Ending.INTERRUPTED, error="Ctrl-C")


def test_show_prints_the_table(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    write_report_json(tmp_path / "report.json", [OK], finished=True)
    assert main(["show", str(tmp_path)]) == EXIT_OK
    out = capsys.readouterr().out.splitlines()
    assert out[0].split() == [
        "scenario",
        "result",
        "checks",
        "sim_s",
        "wall_s",
        "frames",
        "bus_%",
        "seed",
    ]
    assert set(out[1]) <= {"-", " "}
    assert out[2].split() == ["passive_sync", "PASS", "1/1", "52.00", "3.25", "4242", "21.5", "7"]
    assert out[-1] == "1/1 scenarios passed"


def test_show_lists_failures_with_their_lines_and_exits_1(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    write_report_json(tmp_path / "report.json", [OK, BAD, INTERRUPTED])
    assert main(["show", str(tmp_path)]) == EXIT_FAILED
    out = capsys.readouterr().out
    rows = {line.split()[0]: line.split() for line in out.splitlines()[2:5]}
    assert rows["force_cap"][1:3] == ["FAIL", "1/2"]
    assert rows["lateral_bend"][1] == "INTERRUPTED"
    assert "FAIL force_cap reaction.force_cap: 140 ms (limit 100 ms)" in out
    assert "(scenarios/force_cap.yaml:20)" in out
    assert "INTERRUPTED lateral_bend: Ctrl-C" in out
    assert "1/3 scenarios passed (run not finished" in out


def test_show_of_a_directory_without_a_report_exits_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["show", str(tmp_path)]) == EXIT_INVALID
    assert f"{tmp_path / 'report.json'}: no report here" in capsys.readouterr().err


def test_plots_are_pngs(tmp_path: Path) -> None:
    t = np.linspace(0, 24, 30)
    q = np.stack([np.cos(t), np.sin(t), 0 * t], axis=1)
    xy = np.stack([np.cos(t), np.sin(t)], axis=1)
    series = Timeseries(t, {"left": SideSeries(q, q, xy, xy), "right": SideSeries(q, q)})
    for path in (
        plot_joints(tmp_path / "j.png", series, "joints"),
        plot_handle_path(tmp_path / "h.png", series, "handle"),
    ):
        data = path.read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 1000

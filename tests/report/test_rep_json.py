"""report.json: content, incremental atomic writes, reading back, and the writer's lifecycle."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from bench.errors import InputError
from bench.report import (
    CheckResult,
    Ending,
    ReportWriter,
    ScenarioResult,
    SideSeries,
    Timeseries,
    read_report,
    write_report_json,
)


def _results() -> list[ScenarioResult]:
    ok = ScenarioResult(
        name="passive_sync",
        checks=(
            CheckResult("ik_consistency", 1.2, 3.0, "deg", True, line=25),
            CheckResult("fk", 0.4, 2.0, "mm", True, line=27),
        ),
        sim_time_s=52.0,
        wall_time_s=3.5,
        frames=123456,
        bus_load_pct=21.5,
        seed=7,
        path="scenarios/passive_sync.yaml",
        line=7,
        params={"speed": 1.0},
    )
    bad = ScenarioResult(
        name="patient_sweep[patient=male_p95-speed=0.5]",
        checks=(
            CheckResult("tracking", 3.41, 1.0, "deg", False, line=26),
            CheckResult("final_state", None, None, "", True, line=28),
        ),
        sim_time_s=60.0,
        wall_time_s=4.0,
        frames=1000,
        bus_load_pct=math.nan,
        path="scenarios/patient_sweep.yaml",
        line=6,
    )
    return [ok, bad]


def test_report_json_content(tmp_path: Path) -> None:
    path = write_report_json(tmp_path / "report.json", _results(), finished=True, meta={"a": 1})
    data = json.loads(path.read_text())
    assert data["format"] == "crawl-bench-report" and data["version"] == 1
    assert data["finished"] is True and data["meta"] == {"a": 1}
    assert data["summary"] == {
        "scenarios": 2,
        "passed": 1,
        "failed": 1,
        "interrupted": 0,
        "errors": 0,
        "not_applicable": 0,
        "pending": 0,
    }
    first, second = data["scenarios"]
    assert first["name"] == "passive_sync" and first["passed"] is True
    assert first["ended"] == "completed" and first["error"] == ""
    assert first["checks"][0] == {
        "name": "ik_consistency",
        "value": 1.2,
        "limit": 3.0,
        "unit": "deg",
        "passed": True,
        "message": "",
        "line": 25,
        "requirements": [],
        "t_s": None,
        "verdict": "pass",
        "basis": "",  # a synthetic result: no patient named (oracles fill entered or true)
    }
    for key, value in {
        "sim_time_s": 52.0,
        "wall_time_s": 3.5,
        "frames": 123456,
        "bus_load_pct": 21.5,
        "seed": 7,
    }.items():
        assert first[key] == value
    assert first["params"] == {"speed": 1.0}
    assert second["passed"] is False
    assert second["bus_load_pct"] is None  # NaN is not JSON
    assert second["checks"][1]["value"] is None


def test_error_and_interrupted_runs_do_not_pass(tmp_path: Path) -> None:
    err = ScenarioResult("a", ended=Ending.ERROR, error="plant exploded")
    check = CheckResult("x", 1, 2, "ms", True)
    intr = ScenarioResult("b", checks=(check,), ended=Ending.INTERRUPTED)
    data = json.loads(write_report_json(tmp_path / "r.json", [err, intr]).read_text())
    assert [s["passed"] for s in data["scenarios"]] == [False, False]
    assert data["scenarios"][0]["ended"] == "error"
    assert data["scenarios"][0]["error"] == "plant exploded"
    assert data["summary"]["errors"] == 1 and data["summary"]["interrupted"] == 1


def test_read_report_round_trips(tmp_path: Path) -> None:
    write_report_json(tmp_path / "report.json", _results())
    report = read_report(tmp_path)
    assert [r.name for r in report.results] == [r.name for r in _results()]
    assert report.results[0] == _results()[0]
    assert not report.finished


@pytest.mark.parametrize(
    ("content", "fragment"),
    [(None, "no report here"), ("{", "cannot read"), ('{"format": "x"}', "not a crawl-bench")],
)
def test_read_report_errors_name_the_file(
    tmp_path: Path, content: str | None, fragment: str
) -> None:
    if content is not None:
        (tmp_path / "report.json").write_text(content)
    with pytest.raises(InputError) as info:
        read_report(tmp_path)
    assert str(info.value).startswith(str(tmp_path / "report.json"))
    assert fragment in str(info.value)


def _series(n: int = 50) -> Timeseries:
    t = np.linspace(0.0, 24.0, n)
    q = np.stack([1.6 + 0.5 * np.cos(t), 1.0 + 0.3 * np.sin(t), 0.4 + 0.2 * np.cos(t)], axis=1)
    xy = np.stack([0.8 + 0.1 * np.cos(t), 0.1 * np.sin(t)], axis=1)
    side = SideSeries(q, q + 0.01, xy, xy + 0.001)
    return Timeseries(t, {"left": side, "right": side})


def test_writer_rewrites_after_each_scenario_and_leaves_no_temp_files(tmp_path: Path) -> None:
    out = tmp_path / "run"
    results = _results()
    writer = ReportWriter(out, meta={"argv": ["bench", "run"]})
    assert json.loads((out / "report.json").read_text())["scenarios"] == []
    writer.add(results[0], _series())
    mid = json.loads((out / "report.json").read_text())
    assert [s["name"] for s in mid["scenarios"]] == ["passive_sync"]
    assert mid["finished"] is False
    stem = mid["scenarios"][0]["files"]["stem"]
    assert stem.startswith("passive_sync-") and stem == results[0].file_stem
    assert mid["scenarios"][0]["plots"] == [f"{stem}_joints.png", f"{stem}_handle.png"]
    for png in mid["scenarios"][0]["plots"]:
        assert (out / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # a crash here would leave this complete report of one scenario
    writer.add(results[1])
    writer.close()
    final = json.loads((out / "report.json").read_text())
    assert final["finished"] is True and len(final["scenarios"]) == 2
    assert final["started_utc"] == mid["started_utc"]
    assert final["scenarios"][1]["plots"] == []
    assert sorted(p.name for p in out.iterdir() if p.name.startswith(".")) == []
    with pytest.raises(ValueError, match="already in the report"):
        writer.add(results[0])


def test_writer_context_marks_an_aborted_run_unfinished(tmp_path: Path) -> None:
    with pytest.raises(KeyboardInterrupt), ReportWriter(tmp_path, plots=False) as w:
        w.add(_results()[0])
        raise KeyboardInterrupt
    data = json.loads((tmp_path / "report.json").read_text())
    assert data["finished"] is False and len(data["scenarios"]) == 1


def test_timeseries_shapes_are_checked() -> None:
    t = np.zeros(3)
    with pytest.raises(ValueError, match=r"left.joints_measured_rad has shape \(2, 3\)"):
        Timeseries(t, {"left": SideSeries(np.zeros((3, 3)), np.zeros((2, 3)))})


def test_a_result_for_a_loaded_scenario_carries_its_id_file_and_lines(tmp_path: Path) -> None:
    from bench.scenario import load_scenario

    root = Path(__file__).resolve().parents[2]
    scenario = load_scenario(root / "scenarios" / "patient_sweep.yaml")[5]
    check = scenario.check("tracking")
    result = ScenarioResult.of(
        scenario,
        checks=(CheckResult(check.name, 0.4, 1.0, "deg", True, line=check.line),),
        sim_time_s=30.0,
    )
    assert result.name == "patient_sweep[patient=male_p95-speed=1.0]"
    assert result.path.endswith("patient_sweep.yaml") and result.line == scenario.line
    assert result.params == {"patient": "male_p95", "speed": 1.0}
    assert result.checks[0].line == check.line and result.passed
    data = json.loads(write_report_json(tmp_path / "r.json", [result]).read_text())
    assert data["scenarios"][0]["params"] == {"patient": "male_p95", "speed": 1.0}


def test_a_crash_while_writing_keeps_the_previous_complete_report(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import bench.report.files as files

    writer = ReportWriter(tmp_path, plots=False)
    writer.add(_results()[0])
    before = (tmp_path / "report.json").read_text()

    def crash(src: str, dst: str) -> None:
        raise OSError("disk full")

    monkeypatch.setattr(files.os, "replace", crash)
    with pytest.raises(OSError, match="disk full"):
        writer.add(_results()[1])
    assert (tmp_path / "report.json").read_text() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["index.html", "junit.xml", "report.json"]

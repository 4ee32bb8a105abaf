"""Parallel, sharded and distributed runs give what a serial run gives: the same verdicts, the
same CAN log bytes, the same verdict lines and report order, the same exit code."""

from __future__ import annotations

import hashlib
import json
import re
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import pytest

from bench.cli import EXIT_FAILED, EXIT_INVALID, EXIT_OK, main

RUNS = Path(__file__).resolve().parents[1] / "scenario" / "runs"
TWO = [str(RUNS / "short_sync.yaml"), str(RUNS / "short_estop.yaml")]
WALL = re.compile(r"\d+\.\d+ s wall")


def _run(report: Path, *extra: str, paths: list[str] = TWO) -> tuple[int, str]:
    import contextlib
    import io

    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        rc = main(["run", *paths, "--report", str(report), "--video", "none", "-q", *extra])
    return rc, out.getvalue()


def _verdicts(report: Path) -> list[tuple[str, bool, str, list[tuple[str, bool]]]]:
    data = json.loads((report / "report.json").read_text())
    return [
        (s["name"], s["passed"], s["ended"], [(c["name"], c["passed"]) for c in s["checks"]])
        for s in data["scenarios"]
    ]


def _logs(report: Path) -> dict[str, str]:
    """CAN log name -> sha256 (the firmware's own output files aside)."""
    return {
        p.name: hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(report.glob("*.log"))
        if p.name != "bench.log"
    }


def _lines(out: str) -> list[str]:
    """stdout without wall times and the report paths (they differ from run to run)."""
    return [WALL.sub("W s wall", x) for x in out.splitlines() if not x.startswith("report: ")]


def _table_rows(out: str) -> list[str]:
    return [" ".join(x.split()[:4]) for x in _lines(out)]


@pytest.fixture(scope="module")
def serial(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, int, str]:
    d = tmp_path_factory.mktemp("serial")
    rc, out = _run(d, "-j", "1")
    return d, rc, out


def test_two_workers_give_what_one_process_gives(
    serial: tuple[Path, int, str], tmp_path: Path
) -> None:
    d1, rc1, out1 = serial
    rc2, out2 = _run(tmp_path, "-j", "2")
    assert rc1 == rc2 == EXIT_OK, out1 + out2
    assert _verdicts(tmp_path) == _verdicts(d1)
    assert [v[0] for v in _verdicts(tmp_path)] == ["short_sync", "short_estop"]  # listed order
    assert _logs(tmp_path) == _logs(d1) and len(_logs(d1)) == 2
    # the same verdict lines in the same order; the table's columns up to sim_s
    assert [x for x in _lines(out2) if x.startswith(("PASS", "FAIL"))] == [
        x for x in _lines(out1) if x.startswith(("PASS", "FAIL"))
    ]
    assert _table_rows(out2)[:6] == _table_rows(out1)[:6]
    j1 = ET.parse(d1 / "junit.xml").getroot()
    j2 = ET.parse(tmp_path / "junit.xml").getroot()
    assert [(c.get("name"), len(c)) for c in j2.iter("testcase")] == [
        (c.get("name"), len(c)) for c in j1.iter("testcase")
    ]
    # the workers' log records reach the parent's bench.log (the e-stop's node warnings)
    assert "WARNING" in (tmp_path / "bench.log").read_text()
    data = json.loads((tmp_path / "report.json").read_text())
    assert data["finished"] is True
    for s in data["scenarios"]:
        assert s["plots"] and all((tmp_path / p).is_file() for p in s["plots"])
    assert (tmp_path / "index.html").read_text().count('class="scenario"') == 2


def test_a_failing_item_fails_the_parallel_run(tmp_path: Path) -> None:
    """A firmware with a bug: exit 1 with -j 2 as with -j 1, and the same failed checks."""
    bad = ["--firmware", "faulty:ignores_estop"]
    rc2, out2 = _run(tmp_path / "j2", "-j", "2", *bad)
    rc1, out1 = _run(tmp_path / "j1", "-j", "1", *bad)
    assert rc1 == rc2 == EXIT_FAILED
    assert _verdicts(tmp_path / "j2") == _verdicts(tmp_path / "j1")
    assert any(not v[1] for v in _verdicts(tmp_path / "j2"))
    fails = [x for x in _lines(out2) if x.startswith("FAIL")]
    assert fails and fails == [x for x in _lines(out1) if x.startswith("FAIL")]


def test_shards_split_the_items_and_show_merges_them(
    serial: tuple[Path, int, str], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    d1, _, _ = serial
    a, b = tmp_path / "a", tmp_path / "b"
    assert _run(a, "--shard", "1/2")[0] == EXIT_OK
    assert _run(b, "--shard", "2/2")[0] == EXIT_OK
    names_a, names_b = [v[0] for v in _verdicts(a)], [v[0] for v in _verdicts(b)]
    assert names_a == ["short_sync"] and names_b == ["short_estop"]
    assert {**_logs(a), **_logs(b)} == _logs(d1)
    assert json.loads((a / "report.json").read_text())["meta"]["shard"] == "1/2"
    capsys.readouterr()
    junit = tmp_path / "merged.xml"
    assert main(["show", str(a), str(b), "--junit", str(junit)]) == EXIT_OK
    shown = capsys.readouterr().out
    assert "short_sync" in shown and "short_estop" in shown and "2/2 scenarios passed" in shown
    root = ET.parse(junit).getroot()
    serial_junit = ET.parse(d1 / "junit.xml").getroot()
    assert root.get("failures") == "0" and root.get("errors") == "0"
    assert root.get("tests") == serial_junit.get("tests")
    assert [c.get("name") for c in root.iter("testcase")] == [
        c.get("name") for c in serial_junit.iter("testcase")
    ]


def _write(d: Path, results: list[Any], finished: bool = True) -> None:
    from bench.report import write_report_json

    d.mkdir()
    write_report_json(d / "report.json", results, finished=finished)


def test_show_merged_fails_on_a_failed_or_unfinished_shard(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from bench.report import CheckResult, Ending, ScenarioResult

    ok = ScenarioResult(name="a", checks=(CheckResult("fk", 0.1, 1.0, "mm", True),))
    bad = ScenarioResult(name="b", checks=(CheckResult("fk", 3.0, 1.0, "mm", False, line=9),))
    pend = ScenarioResult(name="c", ended=Ending.PENDING, error="not run")
    _write(tmp_path / "1", [ok])
    _write(tmp_path / "2", [bad])
    _write(tmp_path / "3", [pend], finished=False)
    j = tmp_path / "j.xml"
    assert main(["show", str(tmp_path / "1"), str(tmp_path / "2"), "--junit", str(j)]) == 1
    assert ET.parse(j).getroot().get("failures") == "1"
    capsys.readouterr()
    assert main(["show", str(tmp_path / "1"), str(tmp_path / "3"), "--junit", str(j)]) == 1
    err = capsys.readouterr().err
    assert "did not finish" in err and str(tmp_path / "3") in err
    assert ET.parse(j).getroot().get("errors") == "1"
    # the same scenario in two shards is an input error naming both
    _write(tmp_path / "4", [ok])
    assert main(["show", str(tmp_path / "1"), str(tmp_path / "4")]) == EXIT_INVALID
    assert "is in two reports" in capsys.readouterr().err


@pytest.mark.parametrize("bad", ["0/2", "3/2", "x", "1/0", "1-2"])
def test_a_bad_shard_is_an_input_error(
    tmp_path: Path, bad: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["run", TWO[0], "--report", str(tmp_path), "--shard", bad]) == EXIT_INVALID
    assert f"--shard {bad}: expected K/N" in capsys.readouterr().err


def test_bad_jobs_and_executor_are_input_errors(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["run", TWO[0], "--report", str(tmp_path), "-j", "0"]) == EXIT_INVALID
    assert "-j 0: expected at least one worker" in capsys.readouterr().err
    assert main(["run", *TWO, "--report", str(tmp_path), "--executor", "ray://x"]) == 2
    assert "--executor ray://x: unknown executor" in capsys.readouterr().err


def test_an_external_firmware_is_not_sent_to_other_machines(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """One external firmware on one bus serves the whole run: never to a remote executor."""
    rc = main(["run", *TWO, "--report", str(tmp_path), "--firmware", "external",
               "--clock", "realtime", "--executor", "dask://127.0.0.1:1"])  # fmt: skip
    assert rc == EXIT_INVALID
    err = capsys.readouterr().err
    assert "scenario 'short_sync' runs on bus" in err and "with -j 1" in err


def test_a_dask_cluster_gives_what_a_local_run_gives(
    serial: tuple[Path, int, str], tmp_path: Path
) -> None:
    distributed = pytest.importorskip("distributed", reason="dask.distributed not installed")
    d1, rc1, _ = serial
    with distributed.LocalCluster(
        host="127.0.0.1", protocol="tcp", n_workers=1, threads_per_worker=1, processes=False,
        dashboard_address=None,
    ) as cluster:  # fmt: skip
        address = cluster.scheduler_address.replace("tcp://", "dask://")
        rc, out = _run(tmp_path, "--executor", address)
    assert rc == rc1 == EXIT_OK, out
    assert _verdicts(tmp_path) == _verdicts(d1)
    assert _logs(tmp_path) == _logs(d1)
    data = json.loads((tmp_path / "report.json").read_text())
    for s in data["scenarios"]:
        assert s["plots"] and all((tmp_path / p).is_file() for p in s["plots"])

"""A cancelled run never looks green: SIGTERM is handled as Ctrl-C (the running scenario is
recorded as interrupted, its record and plots written), every scenario is listed as pending from
the start (a SIGKILL leaves them visible as not run), ``junit.xml`` counts them as errors and
``bench show`` exits 1. Real subprocesses, real signals."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
import xml.etree.ElementTree as ET
from pathlib import Path

from bench.cli import main

RUNS = Path(__file__).resolve().parents[1] / "scenario" / "runs"
TWO = [str(RUNS / "short_sync.yaml"), str(RUNS / "short_estop.yaml")]


def _start(report: Path) -> subprocess.Popen[str]:
    cmd = [sys.executable, "-m", "bench.cli", "run", *TWO, "--report", str(report)]
    return subprocess.Popen(
        [*cmd, "--video", "none", "-q"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def _wait_for_frames(report: Path, proc: subprocess.Popen[str], min_bytes: int = 20_000) -> None:
    """Until the first scenario's CAN log has frames: its steps are running."""
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:
        logs = [p for p in report.glob("short_sync-*.log")]
        if logs and logs[0].stat().st_size > min_bytes:
            return
        assert proc.poll() is None, proc.communicate()
        time.sleep(0.05)
    raise AssertionError("the run never started its steps")


def _report(report: Path) -> dict:  # type: ignore[type-arg]
    return json.loads((report / "report.json").read_text())


def test_sigterm_records_the_running_scenario_as_interrupted(tmp_path: Path) -> None:
    report = tmp_path / "r"
    proc = _start(report)
    _wait_for_frames(report, proc)
    os.kill(proc.pid, signal.SIGTERM)
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 1, (out, err)
    assert "Traceback" not in out + err
    assert "run interrupted" in err
    data = _report(report)
    assert data["finished"] is False
    first, second = data["scenarios"]
    assert first["name"] == "short_sync" and first["ended"] == "interrupted"
    assert first["error"] == "interrupted (SIGTERM)" and first["passed"] is False
    assert first["checks"], "what was recorded up to the signal is judged"
    stem = first["files"]["stem"]
    assert (report / f"{stem}.npz").is_file() and (report / f"{stem}.json").is_file()
    assert first["plots"] and all((report / p).is_file() for p in first["plots"])
    assert second["name"] == "short_estop" and second["ended"] == "pending"
    assert data["summary"]["interrupted"] == 1 and data["summary"]["pending"] == 1
    junit = ET.parse(report / "junit.xml").getroot()
    assert int(junit.get("errors", "0")) == 2, ET.tostring(junit)
    assert "INTERRUPTED" in out and "PENDING" in out


def test_sigkill_leaves_every_scenario_listed_as_not_run(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    report = tmp_path / "r"
    proc = _start(report)
    _wait_for_frames(report, proc, min_bytes=1)
    os.kill(proc.pid, signal.SIGKILL)
    proc.communicate(timeout=60)
    data = _report(report)
    assert data["finished"] is False
    assert [s["ended"] for s in data["scenarios"]] == ["pending", "pending"]
    assert all(s["passed"] is False for s in data["scenarios"])
    junit = ET.parse(report / "junit.xml").getroot()
    assert junit.get("tests") == "2" and junit.get("errors") == "2"
    assert junit.get("failures") == "0"
    assert main(["show", str(report)]) == 1
    shown = capsys.readouterr()
    assert "PENDING short_sync: not run" in shown.out
    assert "PASS" not in shown.out.replace("passed", "")
    assert "the run did not finish" in shown.err


def test_a_boot_timeout_is_an_error_not_an_interruption(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    scn = tmp_path / "boot.yaml"
    scn.write_text(
        "name: boot\ndescription: A firmware whose state frames all fail their CRC.\n"
        "timeout_s: 2\nsteps:\n  - hmi: {command: setup}\n  - wait: {until: ready, timeout_s: 2}\n"
        "checks:\n  - final_state: {state: ready}\n",
        encoding="utf-8",
    )
    report = tmp_path / "r"
    rc = main(["run", str(scn), "--firmware", "faulty:wrong_crc", "--report", str(report),
               "--video", "none", "-q"])  # fmt: skip
    out = capsys.readouterr().out
    assert rc == 1
    [entry] = _report(report)["scenarios"]
    assert entry["ended"] == "error" and "interrupted" not in entry["error"]
    assert entry["error"].startswith("firmware boot: no Controller_State out of boot within 2 s")
    assert "ERROR boot" in out and "INTERRUPTED" not in out
    junit = ET.parse(report / "junit.xml").getroot()
    assert int(junit.get("errors", "0")) == 1


def test_the_report_page_lists_pending_scenarios(tmp_path: Path) -> None:
    from bench.report import ReportWriter
    from bench.scenario import load_scenario

    scenarios = [*load_scenario(TWO[0]), *load_scenario(TWO[1])]
    w = ReportWriter(tmp_path, html=True)
    w.plan(scenarios)
    page = (tmp_path / "index.html").read_text(encoding="utf-8")
    assert page.count("<tr class='pending'>") == 2
    assert "0/2 scenarios passed" in page and "not finished" in page


def test_a_run_prints_verdicts_only(tmp_path: Path) -> None:
    """No PyBullet banner, no log records between the results (they go to DIR/bench.log), a
    binding given on the command line, and help texts in plain words."""
    report = tmp_path / "r"
    binding = Path(__file__).resolve().parents[2] / "assets" / "bindings" / "default.yaml"
    cmd = [sys.executable, "-m", "bench.cli", "run", str(RUNS / "short_estop.yaml"),
           "--report", str(report), "--video", "none", "--binding", str(binding)]  # fmt: skip
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stdout + p.stderr
    assert "pybullet build time" not in p.stdout + p.stderr
    assert "WARNING" not in p.stdout + p.stderr
    assert p.stdout.startswith("PASS short_estop")
    assert "WARNING" in (report / "bench.log").read_text()  # the e-stop's node faults
    assert f"details: {report / 'bench.log'}" in p.stdout
    helps = subprocess.run(
        [sys.executable, "-m", "bench.cli", "run", "--help"], capture_output=True, text=True
    ).stdout
    assert "faulty:wrong_crc" in helps and "2 invalid input" in helps and "--max-sim-s" in helps
    top = subprocess.run(
        [sys.executable, "-m", "bench.cli", "--help"], capture_output=True, text=True
    ).stdout
    assert "``" not in top and "fuzz" in top

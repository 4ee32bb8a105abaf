"""SIGTERM to a parallel run stops every worker and keeps what they wrote: each running
scenario is recorded as interrupted (its record, CAN log and plots on disk), the run says so and
exits 1, as a serial run does. Real subprocesses, real signals."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

RUNS = Path(__file__).resolve().parents[1] / "scenario" / "runs"
TWO = [str(RUNS / "short_sync.yaml"), str(RUNS / "short_estop.yaml")]
#: a third item, queued behind the two running ones: it must not start after the signal
THIRD = str(RUNS / "short_alternating.yaml")


def test_sigterm_stops_every_worker_and_keeps_their_records(tmp_path: Path) -> None:
    report = tmp_path / "r"
    cmd = [sys.executable, "-m", "bench.cli", "run", *TWO, THIRD, "--report", str(report),
           "-j", "2", "--video", "none", "-q"]  # fmt: skip
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 300
    while time.monotonic() < deadline:  # until both workers are in their steps
        logs = [p for p in report.glob("short_*.log") if p.stat().st_size > 20_000]
        if len(logs) == 2:
            break
        assert proc.poll() is None, proc.communicate()
        time.sleep(0.05)
    else:
        raise AssertionError("the workers never started their steps")
    os.kill(proc.pid, signal.SIGTERM)
    out, err = proc.communicate(timeout=300)
    assert proc.returncode == 1, (out, err)
    assert "Traceback" not in out + err and "run interrupted" in err
    data = json.loads((report / "report.json").read_text())
    assert data["finished"] is False
    names = [s["name"] for s in data["scenarios"]]
    assert names == ["short_sync", "short_estop", "short_alternating"]
    *running, queued = data["scenarios"]
    assert queued["ended"] == "pending", queued
    for s in running:
        assert s["ended"] == "interrupted" and s["error"] == "interrupted (SIGTERM)", s
        stem = s["files"]["stem"]
        assert (report / f"{stem}.npz").is_file() and (report / f"{stem}.log").is_file()
        assert s["plots"] and all((report / p).is_file() for p in s["plots"])
    assert out.count("INTERRUPTED") >= 2

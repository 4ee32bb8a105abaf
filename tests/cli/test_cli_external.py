"""The external path: `bench firmware` in one process, `bench run --firmware external --clock
realtime` in another, over the remote bus on loopback, pass a passive synchronous scenario."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest
from firmware_process import FirmwareProcess

from bench.canbus.remote import RemoteServer

SCENARIO = Path(__file__).parents[1] / "scenario" / "runs" / "external_sync.yaml"


#: a wall-clock run the bench could not keep in time (the host busy: the `wall_clock` check)
#: says nothing about the firmware; it is run again, up to this many times in all
ATTEMPTS = 3
HOST_BUSY = "behind the wall clock"
#: the firmware process's own word that the host ran one of its cycles late (`bench firmware`)
FIRMWARE_LATE = "firmware: late:"
#: checks a cycle the firmware process ran late fails without a fault of the firmware's
CYCLE_TIMING = {"cycle_times"}


def _late_firmware_only(doc: dict[str, Any], fw_out: str) -> list[str]:
    """The scenarios that failed on a message's cycle alone while the firmware process said
    the host ran it late: a Python process on this shared host, not the firmware's logic."""
    if FIRMWARE_LATE not in fw_out:
        return []
    out = []
    for s in doc["scenarios"]:
        failed = {c["name"] for c in s["checks"] if not c["passed"]}
        if not s["passed"] and not s.get("error") and failed and failed <= CYCLE_TIMING:
            out.append(s["name"])
    return out


def run_external(
    paths: list[str], report: Path, duration_s: float = 120.0
) -> tuple[subprocess.CompletedProcess[str], dict[str, Any], str]:
    """`bench run PATHS --firmware external` against `bench firmware` over a remote bus: the
    completed process, report.json and the firmware's output of the last attempt."""
    for attempt in range(1, ATTEMPTS + 1):
        out = report / f"attempt{attempt}"
        with (
            RemoteServer(start_timeout_s=15) as server,
            FirmwareProcess(server.spec, duration_s) as firmware,
        ):
            run = subprocess.run(
                [sys.executable, "-m", "bench.cli", "run", *paths, "--firmware", "external",
                 "--clock", "realtime", "--bus", server.spec, "--report", str(out), "-q"],
                capture_output=True,
                text=True,
                timeout=240,
            )  # fmt: skip
        doc = json.loads((out / "report.json").read_text())
        busy = [s["name"] for s in doc["scenarios"] if HOST_BUSY in (s.get("error") or "")]
        late = _late_firmware_only(doc, firmware.output)
        if not busy and not late:
            return run, doc, firmware.output
        if busy:
            print(f"attempt {attempt}: the host was too busy for {', '.join(busy)}")
        if late:
            print(f"attempt {attempt}: the host ran the firmware process late in "
                  f"{', '.join(late)}")  # fmt: skip
    return run, doc, firmware.output


@pytest.mark.realtime
def test_external_firmware_passes_a_passive_sync_scenario(tmp_path: Path) -> None:
    run, report, fw_out = run_external([str(SCENARIO)], tmp_path)
    [scenario] = report["scenarios"]
    print(f"\nexternal firmware: {scenario['name']} passed={scenario['passed']}, "
          f"{scenario['sim_time_s']:.1f} s, {scenario['frames']} frames")  # fmt: skip
    assert run.returncode == 0, run.stdout + run.stderr + fw_out
    assert scenario["passed"]
    checks = {c["name"]: c for c in scenario["checks"]}
    assert checks["wall_clock"]["passed"], "the bench kept the wall clock and says so"
    assert list(tmp_path.glob("*/*.log")), "the CAN log is written"


SHIPPED = Path(__file__).parents[2] / "scenarios"


@pytest.mark.realtime
def test_one_external_firmware_runs_a_directory_of_shipped_scenarios(tmp_path: Path) -> None:
    """A long-running firmware left in e-stop, in fault and in idle by one scenario is brought
    back to idle for the next; every one passes over the remote bus on the wall clock."""
    lib = tmp_path / "lib"
    lib.mkdir()
    for name in ("estop_during_motion", "e2e_corruption", "heartbeat_loss"):
        (lib / f"{name}.yaml").write_text((SHIPPED / f"{name}.yaml").read_text())
    run, report, fw_out = run_external([str(lib)], tmp_path / "r")
    got = {s["name"]: s["passed"] for s in report["scenarios"]}
    failed = [f"{s['name']}: {c['name']}: {c['message']}" for s in report["scenarios"]
              for c in s["checks"] if not c["passed"]]  # fmt: skip
    assert run.returncode == 0, "\n".join(failed) + run.stderr[-2000:] + fw_out[-2000:]
    assert got == {"e2e_corruption": True, "estop_during_motion": True, "heartbeat_loss": True}


@pytest.mark.realtime
def test_a_firmware_that_goes_silent_is_named_within_half_a_second(tmp_path: Path) -> None:
    with RemoteServer(start_timeout_s=15) as server, FirmwareProcess(server.spec, 8.0):
        run = subprocess.run(
            [sys.executable, "-m", "bench.cli", "run", str(SHIPPED / "passive_sync.yaml"),
             "--firmware", "external", "--clock", "realtime", "--bus", server.spec,
             "--report", str(tmp_path), "-q"],
            capture_output=True,
            text=True,
            timeout=120,
        )  # fmt: skip
    [scenario] = json.loads((tmp_path / "report.json").read_text())["scenarios"]
    assert run.returncode == 1 and not scenario["passed"]
    alive = next(c for c in scenario["checks"] if c["name"] == "firmware.alive")
    assert "the firmware went silent: no Controller_Heartbeat for 0.5" in alive["message"]
    assert scenario["sim_time_s"] < 15  # noticed, not waited out
    assert list(tmp_path.glob("*.log")), "the CAN log is kept"

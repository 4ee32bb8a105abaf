"""The external path: `bench firmware` in one process, `bench run --firmware external --clock
realtime` in another, over the remote bus on loopback, pass a passive synchronous scenario."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from firmware_process import FirmwareProcess

from bench.canbus.remote import RemoteServer

SCENARIO = Path(__file__).parents[1] / "scenario" / "runs" / "external_sync.yaml"


@pytest.mark.realtime
def test_external_firmware_passes_a_passive_sync_scenario(tmp_path: Path) -> None:
    with RemoteServer(start_timeout_s=15) as server, FirmwareProcess(server.spec) as firmware:
        run = subprocess.run(
            [sys.executable, "-m", "bench.cli", "run", str(SCENARIO), "--firmware", "external",
             "--clock", "realtime", "--bus", server.spec, "--report", str(tmp_path), "-q"],
            capture_output=True,
            text=True,
            timeout=180,
        )  # fmt: skip
    fw_out = firmware.output
    report = json.loads((tmp_path / "report.json").read_text())
    [scenario] = report["scenarios"]
    print(f"\nexternal firmware: {scenario['name']} passed={scenario['passed']}, "
          f"{scenario['sim_time_s']:.1f} s, {scenario['frames']} frames")  # fmt: skip
    assert run.returncode == 0, run.stdout + run.stderr + fw_out
    assert scenario["passed"]
    assert list(tmp_path.glob("*.log")), "the CAN log is written"


SHIPPED = Path(__file__).parents[2] / "scenarios"


@pytest.mark.realtime
def test_one_external_firmware_runs_a_directory_of_shipped_scenarios(tmp_path: Path) -> None:
    """A long-running firmware left in e-stop, in fault and in idle by one scenario is brought
    back to idle for the next; every one passes over the remote bus on the wall clock."""
    lib = tmp_path / "lib"
    lib.mkdir()
    for name in ("estop_during_motion", "e2e_corruption", "heartbeat_loss"):
        (lib / f"{name}.yaml").write_text((SHIPPED / f"{name}.yaml").read_text())
    with RemoteServer(start_timeout_s=15) as server, FirmwareProcess(server.spec) as firmware:
        run = subprocess.run(
            [sys.executable, "-m", "bench.cli", "run", str(lib), "--firmware", "external",
             "--clock", "realtime", "--bus", server.spec, "--report", str(tmp_path / "r"), "-q"],
            capture_output=True,
            text=True,
            timeout=240,
        )  # fmt: skip
    report = json.loads((tmp_path / "r" / "report.json").read_text())
    got = {s["name"]: s["passed"] for s in report["scenarios"]}
    failed = [f"{s['name']}: {c['name']}: {c['message']}" for s in report["scenarios"]
              for c in s["checks"] if not c["passed"]]  # fmt: skip
    assert run.returncode == 0, "\n".join(failed) + run.stderr[-2000:] + firmware.output[-2000:]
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

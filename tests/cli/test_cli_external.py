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

"""Cross-process bus: a python-can-remote server on loopback, nodes and controller apart."""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

import pytest

from bench.canbus import BenchClock, CanPort, default_codec, open_bus
from bench.canbus.remote import RemoteServer
from bench.protocol import DriveCommand, DriveState

pytest.importorskip("can_remote", reason="python-can-remote is not installed")

HERE = Path(__file__).resolve().parent


def _wait_ready(proc: subprocess.Popen[str], timeout_s: float) -> None:
    import selectors

    sel = selectors.DefaultSelector()
    assert proc.stdout is not None
    sel.register(proc.stdout, selectors.EVENT_READ)
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            err = proc.stderr.read() if proc.stderr else ""
            raise AssertionError(f"nodes process exited: {err}")
        if sel.select(timeout=0.1):
            line = proc.stdout.readline()
            if line.strip() == "READY":
                return
    raise AssertionError("nodes process did not get ready in time")


def test_setpoints_and_status_across_processes() -> None:
    codec = default_codec()
    with RemoteServer(start_timeout_s=15) as server:
        nodes = subprocess.Popen(
            [
                sys.executable,
                str(HERE / "remote_nodes.py"),
                "--bus",
                server.spec,
                "--duration",
                "20",
                "--nodes",
                "left.handle_x,safety",
            ],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        try:
            _wait_ready(nodes, 20)
            clock = BenchClock()
            with CanPort(open_bus(server.spec), codec, clock, name="controller") as ctrl:
                start = time.monotonic()
                deadline = start + 15
                last: dict[str, float] = {}
                statuses = 0
                target = 1.3
                next_send = 0.0
                while time.monotonic() < deadline:
                    now = time.monotonic() - start
                    clock.advance_to(now)
                    if now >= next_send:
                        next_send += 0.005
                        cmd = DriveCommand.SHUTDOWN if now < 0.2 else DriveCommand.ENABLE_OPERATION
                        ctrl.send("LeftHandleX_Setpoint", {"Command": cmd, "Position": target})
                    for f in ctrl.poll():
                        if f.ok and f.name == "LeftHandleX_Status":
                            statuses += 1
                            last = f.decoded.values if f.decoded else last
                    if (
                        last.get("State") == DriveState.OPERATION_ENABLED
                        and abs(last.get("Position", 0.0) - target) < 1e-3
                    ):
                        break
                    time.sleep(0.001)
                assert last, "no drive status arrived from the nodes process"
                assert last["State"] == DriveState.OPERATION_ENABLED, last
                assert last["Position"] == pytest.approx(target, abs=1e-3)
                assert statuses > 10
                assert ctrl.stats.rejected.get("crc", 0) == 0
        finally:
            nodes.kill()
            nodes.wait(timeout=10)
            if nodes.stdout:
                nodes.stdout.close()
            if nodes.stderr:
                nodes.stderr.close()

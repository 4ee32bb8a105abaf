"""Bus factory: spec strings, errors that name the spec, socketcan where vcan0 exists."""

from __future__ import annotations

import can
import pytest

from bench.canbus import BenchClock, CanPort, default_codec, open_bus, parse_spec
from bench.canbus.vcan import interface_exists
from bench.canbus.vcan import main as vcan_main
from bench.errors import BusError


def test_parse_spec() -> None:
    s = parse_spec("pcan:PCAN_USBBUS1@500000")
    assert (s.interface, s.channel, s.bitrate) == ("pcan", "PCAN_USBBUS1", 500000)
    s = parse_spec("remote:ws://127.0.0.1:5000/")
    assert (s.interface, s.channel, s.bitrate) == ("remote", "ws://127.0.0.1:5000/", None)
    assert parse_spec("virtual").channel is None
    assert parse_spec("socketcan:vcan0").channel == "vcan0"


def test_virtual_bus_carries_frames_with_bench_timestamps(channel: str) -> None:
    with open_bus(f"virtual:{channel}") as a, open_bus(f"virtual:{channel}") as b:
        a.send(
            can.Message(
                arbitration_id=0x123, data=b"\x01\x02", is_extended_id=False, timestamp=12.5
            )
        )
        msg = b.recv(timeout=1.0)
        assert msg is not None and msg.arbitration_id == 0x123 and msg.timestamp == 12.5
        assert b.recv(timeout=0) is None


def test_shutdown_is_idempotent(channel: str) -> None:
    bus = open_bus(f"virtual:{channel}")
    port = CanPort(bus, default_codec(), BenchClock())
    port.close()
    port.close()
    bus.shutdown()


def test_unknown_interface_is_named() -> None:
    with pytest.raises(BusError, match="unknown interface 'virtaul'.*did you mean 'virtual'"):
        open_bus("virtaul:x")
    with pytest.raises(BusError, match="empty bus spec"):
        open_bus("")
    with pytest.raises(BusError, match="bitrate 'fast'"):
        open_bus("pcan:PCAN_USBBUS1@fast")


def test_remote_without_address_is_an_error() -> None:
    with pytest.raises(BusError, match="remote:ws://"):
        open_bus("remote:")


def test_socketcan_without_interface_says_how_to_get_one() -> None:
    if interface_exists("vcan-nonexist"):
        pytest.skip("odd host")
    with pytest.raises(BusError, match="bench vcan-up"):
        open_bus("socketcan:vcan-nonexist")


@pytest.mark.parametrize(
    ("stderr", "hint"),
    [
        ("Error: Unknown device type.", "this kernel has no vcan module"),
        ("RTNETLINK answers: Operation not permitted", "needs root or CAP_NET_ADMIN"),
    ],
)
def test_vcan_up_explains_why_it_cannot(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str], stderr: str, hint: str
) -> None:
    """No side effect on the host: the ip commands are simulated."""
    import subprocess

    from bench.canbus import vcan

    calls: list[list[str]] = []

    def fake_run(cmd: list[str]) -> subprocess.CompletedProcess[str]:
        calls.append(cmd)
        rc = 1 if cmd[:3] == ["ip", "link", "add"] else 0
        return subprocess.CompletedProcess(cmd, rc, "", stderr if rc else "")

    monkeypatch.setattr(vcan, "_run", fake_run)
    monkeypatch.setattr(vcan, "interface_exists", lambda name="vcan0": False)
    monkeypatch.setattr(vcan.shutil, "which", lambda name: f"/usr/bin/{name}")
    monkeypatch.setattr(vcan.sys, "platform", "linux")
    assert vcan_main(["vcan7"]) == 1
    err = capsys.readouterr().err
    assert err.startswith("error: cannot create vcan7") and hint in err
    assert ["ip", "link", "add", "dev", "vcan7", "type", "vcan"] in calls


def test_vcan_up_brings_the_interface_up(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    import subprocess

    from bench.canbus import vcan

    calls: list[list[str]] = []

    def fake_run(cmd: list[str]) -> subprocess.CompletedProcess[str]:
        calls.append(cmd)
        return subprocess.CompletedProcess(cmd, 0, "", "")

    monkeypatch.setattr(vcan, "_run", fake_run)
    monkeypatch.setattr(vcan, "interface_exists", lambda name="vcan0": False)
    monkeypatch.setattr(vcan.shutil, "which", lambda name: f"/usr/bin/{name}")
    monkeypatch.setattr(vcan.sys, "platform", "linux")
    assert vcan_main([]) == 0
    assert "vcan0 is up" in capsys.readouterr().out
    assert calls[-2:] == [
        ["ip", "link", "add", "dev", "vcan0", "type", "vcan"],
        ["ip", "link", "set", "up", "vcan0"],
    ]


@pytest.mark.vcan
def test_socketcan_vcan0_round_trip() -> None:
    if not interface_exists("vcan0"):
        pytest.skip("no vcan0 on this host (run 'bench vcan-up'; this kernel may lack vcan)")
    codec = default_codec()
    clock = BenchClock()
    with (
        CanPort(open_bus("socketcan:vcan0"), codec, clock) as a,
        CanPort(open_bus("socketcan:vcan0"), codec, clock) as b,
    ):
        a.send("LeftHandleX_Setpoint", {"Command": 3, "Position": 1.2})
        frames = []
        for _ in range(100):
            frames += b.poll()
            if frames:
                break
            import time

            time.sleep(0.01)
        assert frames and frames[0].ok and frames[0].name == "LeftHandleX_Setpoint"


@pytest.mark.parametrize("spec", ["socketcan", "virtual:a b", "remote:localhost", "pcan:X@fast"])
def test_the_bus_and_the_scenario_loader_read_one_spec_grammar(spec: str) -> None:
    from bench.scenario.loader import bus_spec_problem

    problem = bus_spec_problem(spec)
    assert problem is not None
    with pytest.raises(BusError) as e:
        parse_spec(spec)
    assert str(e.value) == problem

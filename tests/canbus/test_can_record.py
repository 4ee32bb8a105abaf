"""Recording: every frame, in bench time, to .blf/.asc/.log; read back and decoded."""

from __future__ import annotations

import shutil
from pathlib import Path

import can
import pytest

from bench.canbus import BenchClock, CanPort, Recorder, default_codec, open_bus
from bench.errors import BusError
from bench.nodes import NodeHost
from bench.testing import FakePlant

CODEC = default_codec()


def _run(spec: str, rec: Recorder, steps: int = 200) -> tuple[NodeHost, CanPort]:
    clock = BenchClock()
    host = NodeHost(open_bus(spec), FakePlant(), clock, recorder=rec)
    ctrl = CanPort(open_bus(spec), CODEC, clock, name="ctrl")
    for i in range(steps):
        if i % 5 == 0:
            ctrl.send("LeftHandleX_Setpoint", {"Command": 1 if i < 20 else 3, "Position": 1.25})
        host.step(0.001)
        ctrl.poll()
    return host, ctrl


def _read(path: Path) -> list[can.Message]:
    with can.LogReader(path) as reader:
        return list(reader)


@pytest.mark.parametrize("suffix", [".blf", ".asc", ".log"])
def test_recorded_log_reads_back_and_every_frame_decodes(
    tmp_path: Path, vspec: str, suffix: str
) -> None:
    path = tmp_path / f"run{suffix}"
    with Recorder(path) as rec:
        host, ctrl = _run(vspec, rec)
        sent_by_ctrl = ctrl.stats.sent
        sent_by_nodes = host.port.stats.sent
        host.close()
        ctrl.close()
    msgs = _read(path)
    assert len(msgs) == sent_by_ctrl + sent_by_nodes == rec.frames
    names = set()
    for m in msgs:
        db_msg = CODEC.db.get_message_by_frame_id(m.arbitration_id)
        values = db_msg.decode(bytes(m.data))  # cantools decodes every recorded frame
        assert values
        names.add(db_msg.name)
        CODEC.decode(m.arbitration_id, bytes(m.data))  # and every CRC and range holds
    assert {"LeftHandleX_Setpoint", "LeftHandleX_Status", "Safety_Status"} <= names
    stamps = [m.timestamp for m in msgs]
    assert stamps == sorted(stamps)
    span = stamps[-1] - stamps[0]
    assert 0.15 < span <= 0.2 + 1e-6  # bench time: 200 steps of 1 ms, not wall time


@pytest.mark.parametrize("suffix", [".blf", ".asc", ".log"])
def test_a_crash_loses_nothing_already_received(tmp_path: Path, vspec: str, suffix: str) -> None:
    path = tmp_path / f"crash{suffix}"
    rec = Recorder(path)
    host, ctrl = _run(vspec, rec, steps=100)
    # the process "dies" here: no close(), no header rewrite; copy the file as it is on disk
    snapshot = tmp_path / f"snapshot{suffix}"
    shutil.copyfile(path, snapshot)
    msgs = _read(snapshot)
    assert len(msgs) == rec.frames
    rec.close()
    host.close()
    ctrl.close()


def test_unsupported_format_is_an_error(tmp_path: Path) -> None:
    with pytest.raises(BusError, match="unsupported log format"):
        Recorder(tmp_path / "x.csvx")


def _odd_frames() -> list[tuple[can.Message, float, bool]]:
    """Standard, extended, remote, error and FD frames, one stamped before the first."""
    return [
        (can.Message(arbitration_id=0x30, data=bytes([0xDB, 0x10, 0, 0xFF]), is_extended_id=False),
         0.001, True),
        (can.Message(arbitration_id=0x18FF50E5, data=b"\x01\x02", is_extended_id=True), 0.002,
         False),
        (can.Message(arbitration_id=0x123, is_remote_frame=True, dlc=4, is_extended_id=False),
         0.0005, True),
        (can.Message(is_error_frame=True, arbitration_id=0, data=b"", is_extended_id=False), 1.5,
         True),
        (can.Message(arbitration_id=0x7, data=bytes(range(12)), is_fd=True, bitrate_switch=True,
                     error_state_indicator=True, is_extended_id=False), 123.456789, False),
        (can.Message(arbitration_id=0x711, data=b"", is_extended_id=False), 2.0, True),
    ]  # fmt: skip


def test_candump_writer_writes_python_cans_bytes(tmp_path: Path) -> None:
    """The fast .log writer gives byte for byte what python-can's CanutilsLogWriter gives."""
    ours, theirs = tmp_path / "ours.log", tmp_path / "theirs.log"
    rec = Recorder(ours)
    ref = can.Logger(theirs)
    for msg, t, rx in _odd_frames():
        rec.record(msg, t, is_rx=rx)
        copy = can.Message(
            timestamp=t, arbitration_id=msg.arbitration_id, is_extended_id=msg.is_extended_id,
            is_remote_frame=msg.is_remote_frame, is_error_frame=msg.is_error_frame, dlc=msg.dlc,
            data=msg.data, is_rx=rx, channel=0, is_fd=msg.is_fd,
            bitrate_switch=msg.bitrate_switch, error_state_indicator=msg.error_state_indicator,
            check=False,
        )  # fmt: skip
        ref.on_message_received(copy)
    rec.close()
    ref.stop()
    assert ours.read_bytes() == theirs.read_bytes()
    assert rec.frames == len(_odd_frames()) and rec.busy_s > 0.0

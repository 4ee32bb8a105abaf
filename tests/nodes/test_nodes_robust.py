"""Garbage on the bus: counted and logged by kind, never raised out of the node loop."""

from __future__ import annotations

import logging
import random
from collections.abc import Iterator

import can
import pytest
from nodeharness import Bench

from bench.nodes import DriveNode
from bench.protocol import DriveCommand as C
from bench.protocol import DriveState as S


@pytest.fixture
def bench(vspec: str) -> Iterator[Bench]:
    b = Bench(vspec)
    yield b
    b.close()


def _raw(b: Bench, **kw: object) -> None:
    b.ctrl.bus.send(can.Message(timestamp=b.clock.now_s, **kw))  # type: ignore[arg-type]


def _enable(b: Bench) -> None:
    b.drive(C.SHUTDOWN)
    b.run(0.02)
    b.drive(C.ENABLE_OPERATION)
    b.run(0.02)


def test_unknown_ids_wrong_dlc_error_and_remote_frames_are_counted_and_logged(
    bench: Bench, caplog: pytest.LogCaptureFixture
) -> None:
    _enable(bench)
    caplog.set_level(logging.WARNING, logger="bench.canbus.port")
    setpoint = bench.codec.spec("LeftHandleX_Setpoint").frame_id
    _raw(bench, arbitration_id=0x5AB, data=b"\x00" * 8, is_extended_id=False)
    _raw(bench, arbitration_id=0x18FF0001, data=b"\x01\x02", is_extended_id=True)
    _raw(bench, arbitration_id=setpoint, data=b"\x00\x01\x02", is_extended_id=False)  # DLC 3
    _raw(bench, arbitration_id=0, is_error_frame=True, is_extended_id=False)
    _raw(bench, arbitration_id=setpoint, is_remote_frame=True, dlc=8, is_extended_id=False)
    bench.run(0.01)
    rej = bench.host.port.stats.rejected
    assert rej["unknown_id"] == 2
    assert rej["dlc"] == 1
    assert rej["error_frame"] == 1
    assert rej["remote_frame"] == 1
    text = caplog.text
    for kind in ("unknown_id", "dlc", "error_frame", "remote_frame"):
        assert f"({kind}, #1)" in text
    assert "0x5AB" in text
    node = bench.host.node("left.handle_x")
    assert isinstance(node, DriveNode) and node.state == S.OPERATION_ENABLED  # one bad DLC only


def test_garbage_payloads_on_every_known_id_are_rejected(bench: Bench) -> None:
    _enable(bench)
    rng = random.Random(1)
    ids = [m.frame_id for m in bench.codec.messages if m.protected]
    n = 0
    for _ in range(20):
        for fid in ids:
            spec = bench.codec.by_id(fid)
            assert spec is not None
            _raw(
                bench,
                arbitration_id=fid,
                data=bytes(rng.randrange(256) for _ in range(spec.dlc)),
                is_extended_id=False,
            )
            n += 1
        bench.step(1)
    stats = bench.host.port.stats
    # a random byte matches the CRC one time in 256; those then fail the counter or a range
    assert stats.rejected["crc"] >= n * 0.97
    assert stats.rejected_total >= n - 3
    assert sum(bench.host.node_errors.values()) == 0
    bench.run(0.1)  # the host still runs and talks
    assert bench.seen["Safety_Status"] > 0


def test_a_node_that_raises_is_counted_and_the_others_go_on(
    bench: Bench, caplog: pytest.LogCaptureFixture
) -> None:
    node = bench.host.node("right.handle_z")

    class BrokenPlant:
        """The node's view of the plant, with a bug in the reading it needs every step."""

        def __init__(self, plant: object) -> None:
            self._plant = plant

        def read(self, axis: str) -> object:
            raise RuntimeError("simulated node bug")

        fault = read

        def __getattr__(self, name: str) -> object:
            return getattr(self._plant, name)

    node.plant = BrokenPlant(node.plant)  # type: ignore[assignment]  # update and tx read it
    with caplog.at_level(logging.ERROR, logger="bench.nodes.host"):
        bench.run(0.05)
    assert bench.host.node_errors["right.handle_z.update"] == 50
    assert bench.host.node_errors["right.handle_z.tx RightHandleZ_Status"] == 11
    assert "simulated node bug" in caplog.text
    assert bench.seen["LeftHandleX_Status"] == 11
    assert "RightHandleZ_Status" not in bench.seen


def test_a_flood_of_unknown_frames_does_not_block_the_step(bench: Bench) -> None:
    for i in range(5000):
        _raw(bench, arbitration_id=0x600 + (i % 16), data=b"\xff", is_extended_id=False)
    bench.step(1)
    assert bench.host.port.stats.rejected["unknown_id"] == 5000

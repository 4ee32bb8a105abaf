"""Frame lengths with worst-case stuffing and the bus-load meter."""

from __future__ import annotations

import can
import pytest

from bench.canbus import BenchClock, BusLoadMeter, frame_bits, open_bus
from bench.canbus.budget import budget
from bench.nodes import NodeHost
from bench.testing import FakePlant


def test_frame_bits_worst_case() -> None:
    assert frame_bits(8) == 135  # 55 + 10 n for 11-bit ids (Davis et al. 2007)
    assert frame_bits(0) == 55
    assert [frame_bits(n) for n in range(9)] == [55 + 10 * n for n in range(9)]
    assert frame_bits(8, extended=True) == 160


def test_meter_window() -> None:
    m = BusLoadMeter(bitrate=1_000_000, window_s=0.1)
    msg = can.Message(arbitration_id=1, data=bytes(8), is_extended_id=False)
    for i in range(100):
        m.add(msg, i * 0.001)
    assert m.load(0.099) == pytest.approx(100 * 135 / 100_000)
    assert m.load(0.1505) == pytest.approx(49 * 135 / 100_000)  # 0.051 .. 0.099 s
    assert m.total_frames == 100 and m.mean_load(0.1) == pytest.approx(0.135)


def test_measured_load_of_the_nodes_matches_the_budget(vspec: str) -> None:
    meter = BusLoadMeter(window_s=1.0)
    clock = BenchClock()
    with NodeHost(open_bus(vspec), FakePlant(), clock, meter=meter) as host:
        host.run(2.0)
        senders = {n.name for n in host.nodes}
    expected = sum(ln.bits_per_s for ln in budget(host.codec) if ln.sender in senders) / 1e6
    assert meter.load(clock.now_s) == pytest.approx(expected, rel=0.02)

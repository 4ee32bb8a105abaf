"""Fault injection: each kind and what the receiving side sees."""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable, Iterator

import pytest

from bench.canbus import BenchClock, CanPort, FaultInjector, FaultSpec, RxFrame, open_bus
from bench.errors import InputError
from bench.nodes import DriveNode, NodeHost
from bench.protocol import DriveState, NodeFault
from bench.testing import FakePlant

STATUS = "LeftHandleX_Status"
IN_300_MS = 61  # every 5 ms from the first step (t = 1 ms) to t = 300 ms


class Harness:
    """Nodes with a fault injector on their port, and a controller port that keeps time stamps."""

    def __init__(self, spec: str, *faults: FaultSpec) -> None:
        self.clock = BenchClock()
        self.host = NodeHost(open_bus(spec), FakePlant(), self.clock)
        self.injector = FaultInjector(self.host.codec, faults)
        self.host.port.injector = self.injector
        self.ctrl = CanPort(open_bus(spec), self.host.codec, self.clock, name="ctrl")
        self.frames: list[RxFrame] = []

    def run(self, until_s: float, enable: bool = True) -> None:
        i = round(self.clock.now_s / 0.001)
        while self.clock.now_s < until_s - 1e-9:
            if i % 5 == 0:
                cmd = 3 if enable and i >= 20 else 1
                self.ctrl.send("LeftHandleX_Setpoint", {"Command": cmd, "Position": 1.25})
            self.host.step(0.001)
            self.frames += self.ctrl.poll()
            i += 1

    def times(self, name: str, ok: bool = True) -> list[float]:
        return [f.time_s for f in self.frames if f.name == name and f.ok == ok]

    def rejected(self) -> Counter[str]:
        return self.ctrl.stats.rejected

    def close(self) -> None:
        self.host.close()
        self.ctrl.close()


Make = Callable[..., Harness]


@pytest.fixture
def make(vspec: str) -> Iterator[Make]:
    made: list[Harness] = []

    def _make(*faults: FaultSpec) -> Harness:
        h = Harness(vspec, *faults)
        made.append(h)
        return h

    yield _make
    for h in made:
        h.close()


def test_no_fault_no_rejection(make: Make) -> None:
    h = make()
    h.run(0.3)
    assert h.ctrl.stats.rejected_total == 0
    assert len(h.times(STATUS)) == IN_300_MS


def test_drop(make: Make) -> None:
    h = make(FaultSpec("drop", STATUS, start_s=0.1, end_s=0.15))
    h.run(0.3)
    t = h.times(STATUS)
    assert not [x for x in t if 0.1 < x <= 0.15]
    assert len(t) == IN_300_MS - 10 - 1  # 10 dropped, the first after the gap fails the counter
    assert h.rejected() == Counter({"counter_skipped": 1})
    assert h.injector.applied["drop"] == 10


def test_delay(make: Make) -> None:
    h = make(FaultSpec("delay", STATUS, start_s=0.1, end_s=0.2, delay_s=0.05))
    h.run(0.4)
    t = h.times(STATUS)
    assert not [x for x in t if 0.1 < x <= 0.15]  # held back
    received = len(t) + len(h.times(STATUS, ok=False))
    assert received == IN_300_MS + 20  # nothing lost: 81 frames in 400 ms
    # after the window live frames overtake the delayed ones: only the counter check sees it
    assert h.ctrl.stats.rejected_total >= 1
    assert set(h.rejected()) <= {"counter_skipped", "counter_repeated"}


def test_delay_keeps_order_when_all_frames_are_delayed(make: Make) -> None:
    h = make(FaultSpec("delay", STATUS, delay_s=0.012))
    h.run(0.3)
    assert h.ctrl.stats.rejected_total == 0
    first = h.times(STATUS)[0]
    assert first == pytest.approx(0.001 + 0.012, abs=1.5e-3)


def test_duplicate(make: Make) -> None:
    h = make(FaultSpec("duplicate", STATUS, start_s=0.1, end_s=0.15))
    h.run(0.3)
    assert h.rejected() == Counter({"counter_repeated": 10})
    assert len(h.times(STATUS)) == IN_300_MS


def test_corrupt_payload(make: Make) -> None:
    h = make(FaultSpec("corrupt", STATUS, start_s=0.1, end_s=0.12))
    h.run(0.3)
    assert h.rejected()["crc"] == 4
    assert h.ctrl.stats.by_message[(STATUS, "crc")] == 4


def test_freeze_counter(make: Make) -> None:
    h = make(FaultSpec("freeze_counter", STATUS, start_s=0.1, end_s=0.13))
    h.run(0.3)
    rej = h.rejected()
    assert rej["crc"] == 0  # the CRC was recomputed: only the counter check can see it
    assert rej["counter_repeated"] == 5  # 6 frames in the window, the first sets the value
    assert rej["counter_skipped"] == 1  # the live counter is back after the window


def test_bad_crc(make: Make) -> None:
    h = make(FaultSpec("bad_crc", STATUS, start_s=0.1, end_s=0.12, every=2))
    h.run(0.3)
    assert h.rejected()["crc"] == 2


def test_silence_a_node(make: Make) -> None:
    h = make(FaultSpec("silence", node="SafetyNode", start_s=0.05, end_s=0.25))
    h.run(0.3)
    t = h.times("Safety_Status")
    assert not [x for x in t if 0.05 < x <= 0.25]
    assert not [x for x in h.times("SafetyNode_Heartbeat") if 0.05 < x <= 0.25]
    assert len(h.times(STATUS)) == IN_300_MS  # the others go on


def test_rx_drop_of_setpoints_faults_the_drive(make: Make) -> None:
    h = make(FaultSpec("drop", "LeftHandleX_Setpoint", direction="rx", start_s=0.2))
    h.run(0.2)
    drive = h.host.node("left.handle_x")
    assert isinstance(drive, DriveNode)
    assert drive.state == DriveState.OPERATION_ENABLED
    h.run(0.3)
    assert drive.state == DriveState.FAULT
    assert drive.fault_code == NodeFault.COMM_TIMEOUT


def test_fault_spec_from_plain_data() -> None:
    f = FaultSpec.from_dict({"kind": "drop", "message": STATUS, "start_s": 1, "end_s": 2})
    assert f.active(1.5) and not f.active(2.0)
    with pytest.raises(InputError, match="unknown fault kind 'dorp'"):
        FaultSpec("dorp")
    with pytest.raises(InputError, match="unknown fault key 'mesage'"):
        FaultSpec.from_dict({"kind": "drop", "mesage": STATUS})
    with pytest.raises(InputError, match="silence"):
        FaultSpec("silence")
    from bench.canbus import CodecError, default_codec

    inj = FaultInjector(default_codec())
    with pytest.raises(CodecError, match="LeftHandleX_Stat"):
        inj.add(FaultSpec("drop", "LeftHandleX_Stat"))
    with pytest.raises(InputError, match="unknown node 'Safety'"):
        inj.add(FaultSpec("silence", node="Safety"))

"""The nodes' hot-path shortcuts keep the plant seeing what it saw before them.

The setup node enables a drive only while the drive reports itself disabled (enabling an
enabled drive changes nothing): after a fault and reset, or after someone else disabled it, the
next Move enables it again.
"""

from __future__ import annotations

from collections.abc import Iterator

import pytest
from nodeharness import Bench

from bench.plant.api import SETUP_AXES, DriveFault
from bench.protocol import SetupState
from bench.testing import FakePlant

TARGETS = {"BedLift": 0.6, "SupportHeight": 0.22, "SupportForeAft": 0.95}


class CountingPlant(FakePlant):
    def __init__(self) -> None:
        super().__init__()
        self.enables: list[tuple[str, bool]] = []

    def enable(self, axis: str, on: bool = True) -> None:
        self.enables.append((axis, on))
        super().enable(axis, on)


@pytest.fixture
def bench(vspec: str) -> Iterator[Bench]:
    b = Bench(vspec)
    plant = CountingPlant()
    b.plant = plant
    for node in b.host.nodes:
        node.plant = plant
    b.host.plant = plant
    yield b
    b.close()


def _setup_enables(plant: FakePlant) -> list[tuple[str, bool]]:
    assert isinstance(plant, CountingPlant)
    return [e for e in plant.enables if e[0] in SETUP_AXES]


def test_setup_enables_each_drive_once_while_it_stays_enabled(bench: Bench) -> None:
    bench.every("Setup_Command", {"Command": 1, **TARGETS})
    bench.run(0.3)
    assert _setup_enables(bench.plant) == [(a, True) for a in SETUP_AXES]
    assert all(bench.plant.axes[a].enabled for a in SETUP_AXES)


def test_setup_re_enables_a_drive_disabled_behind_its_back(bench: Bench) -> None:
    bench.every("Setup_Command", {"Command": 1, **TARGETS})
    bench.run(0.1)
    bench.plant.enable("setup.support_height", False)
    bench.run(0.01)
    assert bench.plant.axes["setup.support_height"].enabled
    assert _setup_enables(bench.plant)[-1] == ("setup.support_height", True)


def test_setup_re_enables_after_a_fault_reset(bench: Bench) -> None:
    bench.every("Setup_Command", {"Command": 1, **TARGETS})
    bench.run(0.1)
    bench.plant.inject_fault("setup.bed_lift", DriveFault.OVERLOAD)
    bench.run(0.1)
    node = bench.host.node("setup")
    assert node.state == SetupState.FAULT  # type: ignore[attr-defined]
    assert not any(bench.plant.axes[a].enabled for a in SETUP_AXES)
    bench.every("Setup_Command", {"Command": 2, **TARGETS})  # FaultReset
    bench.run(0.1)
    bench.every("Setup_Command", {"Command": 1, **TARGETS})
    bench.run(0.3)
    assert all(bench.plant.axes[a].enabled for a in SETUP_AXES)
    assert bench.status("Setup_Status")["State"] == SetupState.IN_POSITION

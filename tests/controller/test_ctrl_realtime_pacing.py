"""The realtime clock's pacing: after a stall the bench catches up, but no faster than
``CATCH_UP`` times real time, so frames a wall-clock firmware sends 5 ms apart never arrive
10 bench-time steps apart (its setpoints would look lost to the drives).

The pacing rule is checked on a scripted wall clock (exact, whatever the host's load); one
test on the real wall clock runs with the serial ``realtime`` stage."""

from __future__ import annotations

import time
import types

import pytest

import bench.rig
from bench.rig import CATCH_UP, BenchRig, unique_virtual_channel


class ScriptedWall:
    """``time`` for the rig: stepping costs no wall time, ``sleep`` advances it exactly."""

    def __init__(self) -> None:
        self.now = 1000.0

    def monotonic(self) -> float:
        return self.now

    def sleep(self, seconds: float) -> None:
        self.now += seconds


@pytest.fixture
def wall(monkeypatch: pytest.MonkeyPatch) -> ScriptedWall:
    clock = ScriptedWall()
    monkeypatch.setattr(
        bench.rig, "time", types.SimpleNamespace(monotonic=clock.monotonic, sleep=clock.sleep)
    )
    return clock


def test_on_time_the_bench_runs_at_exactly_real_time(wall: ScriptedWall) -> None:
    with BenchRig(bus=unique_virtual_channel("pacing"), clock="realtime") as rig:
        rig.step()
        t0, b0 = wall.now, rig.now_s
        rig.run_for(0.1)
        assert rig.now_s - b0 == pytest.approx(wall.now - t0, abs=1e-9)


def test_after_a_stall_the_bench_catches_up_at_catch_up_times_real_time(wall: ScriptedWall) -> None:
    with BenchRig(bus=unique_virtual_channel("pacing"), clock="realtime") as rig:
        rig.step()  # anchors bench time to the wall clock
        wall.sleep(0.03)  # a 30 ms stall: the bench is 30 steps behind
        t0, b0 = wall.now, rig.now_s
        rig.step()  # the step the stall held back runs at once
        t1, b1 = wall.now, rig.now_s
        for _ in range(20):  # then one step per 1 / CATCH_UP of a step's time
            rig.step()
        ratio = (rig.now_s - b1) / (wall.now - t1)
        assert ratio == pytest.approx(CATCH_UP, rel=1e-6), f"caught up at {ratio:.2f}x real time"
        rig.run_for(0.15)  # at 2x the lag shrinks 0.5 ms a step: gone after ~60 steps
        gained = (rig.now_s - b0) - (wall.now - t0)
        assert gained == pytest.approx(0.03, abs=1e-6), f"made up {gained * 1e3:.1f} of 30 ms"
        assert max(lag for _, lag in rig.lag[-5:]) <= 1e-9, "the bench still lags the wall"


@pytest.mark.realtime
def test_on_the_real_wall_clock_a_stall_is_made_up_no_faster_than_catch_up() -> None:
    with BenchRig(bus=unique_virtual_channel("pacing"), clock="realtime") as rig:
        rig.step()
        time.sleep(0.03)
        t0, b0 = time.monotonic(), rig.now_s
        for _ in range(20):
            rig.step()
        wall, sim = time.monotonic() - t0, rig.now_s - b0
        assert sim / wall <= CATCH_UP * 1.05, f"caught up at {sim / wall:.1f}x real time"
        rig.run_for(0.3)
        gained = (rig.now_s - b0) - (time.monotonic() - t0)
        assert abs(gained - 0.03) < 0.01, f"made up {gained * 1e3:.1f} ms of the 30 ms stall"

"""The realtime clock's pacing: after a stall the bench catches up, but no faster than
``CATCH_UP`` times real time, so frames a wall-clock firmware sends 5 ms apart never arrive
10 bench-time steps apart (its setpoints would look lost to the drives)."""

from __future__ import annotations

import time

from bench.rig import CATCH_UP, BenchRig, unique_virtual_channel


def test_after_a_stall_the_bench_catches_up_at_a_bounded_speed() -> None:
    with BenchRig(bus=unique_virtual_channel("pacing"), clock="realtime") as rig:
        rig.step()  # anchors bench time to the wall clock
        time.sleep(0.03)  # a 30 ms stall: the bench is 30 steps behind
        t0, b0 = time.monotonic(), rig.now_s
        for _ in range(20):
            rig.step()
        wall, bench = time.monotonic() - t0, rig.now_s - b0
        assert bench / wall <= CATCH_UP * 1.05, f"caught up at {bench / wall:.1f}x real time"
        for _ in range(150):  # at 2x the lag shrinks 0.5 ms a step: gone after ~60 steps
            rig.step()
        gained = (rig.now_s - b0) - (time.monotonic() - t0)  # bench time made up on the wall
        assert abs(gained - 0.03) < 0.01, f"made up {gained * 1e3:.1f} ms of the 30 ms stall"

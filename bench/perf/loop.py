"""Real-time factor of the closed loop: plant + emulated nodes + bus + reference controller.

``bench perf loop [--seconds 60] [--node-step-ms 1]`` runs a passive synchronous session on the
virtual clock (setup, start, ``--seconds`` of crawling) and prints the simulated seconds per
wall-clock second, with the frames exchanged.
"""

from __future__ import annotations

import argparse
import time

from bench.controller.states import Command, Mode, State
from bench.rig import BenchRig


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(prog="bench perf loop", description=__doc__)
    ap.add_argument("--seconds", type=float, default=60.0, help="crawl time after setup")
    ap.add_argument("--node-step-ms", type=float, default=1.0, help="node host step")
    args = ap.parse_args(argv)
    with BenchRig(node_step_s=args.node_step_ms / 1000.0) as rig:
        wall0 = time.perf_counter()
        ctrl = rig.controller
        rig.run_until(lambda: ctrl.state is State.IDLE, 5.0, "boot")
        rig.send_hmi(Command.SETUP)
        rig.run_until(lambda: ctrl.state is State.READY, 60.0, "setup")
        setup_s = rig.now_s
        rig.send_hmi(Command.START, mode=int(Mode.PASSIVE_SYNC), repetitions=0)
        rig.run_for(args.seconds)
        wall = time.perf_counter() - wall0
        sim = rig.now_s
        frames = rig.host.port.stats.received + rig.host.port.stats.sent
        print(f"loop: {sim:.1f} s simulated ({setup_s:.1f} s boot+setup) in {wall:.2f} s wall")
        print(f"real-time factor: {sim / wall:.2f}x   target >= 10x")
        print(f"frames on the bus: {frames} ({frames / wall:.0f} frames/s of wall time)")
        print(f"controller state at the end: {ctrl.state.name}, faults: {ctrl.sm.fault.name}")
    return 0

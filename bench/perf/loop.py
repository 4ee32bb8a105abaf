"""Real-time factor of the closed loop: plant + emulated nodes + bus + reference controller.

``bench perf loop [--seconds 60] [--node-step-ms 1] [--compare-pure]`` runs a passive
synchronous session on the virtual clock (boot, setup, start, ``--seconds`` of crawling) and
prints the simulated seconds per wall-clock second, the frames exchanged, and whether the hot
path ran compiled or as plain Python (see bench/_compiled.py). ``--compare-pure`` then runs the
same session again in a child process with ``BENCH_PURE=1`` and prints both factors and their
ratio, measured side by side on the same machine.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time

from bench import _compiled
from bench.protocol import Command, Mode, State
from bench.rig import BenchRig

TARGET = 10.0


def session(seconds: float, node_step_ms: float = 1.0) -> dict[str, float | str]:
    """One benchmark session; its figures."""
    with BenchRig(node_step_s=node_step_ms / 1000.0) as rig:
        wall0 = time.perf_counter()
        ctrl = rig.controller
        rig.run_until(lambda: ctrl.state is State.IDLE, 5.0, "boot")
        rig.send_hmi(Command.SETUP)
        rig.run_until(lambda: ctrl.state is State.READY, 60.0, "setup")
        setup_s = rig.now_s
        rig.send_hmi(Command.START, mode=int(Mode.PASSIVE_SYNC), repetitions=0)
        rig.run_for(seconds)
        wall = time.perf_counter() - wall0
        return {
            "sim_s": rig.now_s,
            "setup_s": setup_s,
            "wall_s": wall,
            "rtf": rig.now_s / wall,
            "frames": rig.host.port.stats.received + rig.host.port.stats.sent,
            "state": ctrl.state.name,
            "fault": ctrl.sm.fault.name,
        }


def _pure_rtf(seconds: float, node_step_ms: float) -> float:
    """The same session in a child process whose hot path runs as plain Python."""
    env = dict(os.environ, **{_compiled.PURE_ENV: "1"})
    code = (
        "from bench.perf.loop import session; "
        f"print('RTF', session({seconds!r}, {node_step_ms!r})['rtf'])"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True
    ).stdout
    return float(next(line for line in out.splitlines() if line.startswith("RTF")).split()[1])


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(prog="bench perf loop", description=__doc__)
    ap.add_argument("--seconds", type=float, default=60.0, help="crawl time after setup")
    ap.add_argument("--node-step-ms", type=float, default=1.0, help="node host step")
    ap.add_argument(
        "--compare-pure",
        action="store_true",
        help="then run the session as plain Python too, and print the ratio",
    )
    args = ap.parse_args(argv)
    r = session(args.seconds, args.node_step_ms)
    print(f"hot path: {_compiled.status()}")
    print(
        f"loop: {r['sim_s']:.1f} s simulated ({r['setup_s']:.1f} s boot+setup) "
        f"in {r['wall_s']:.2f} s wall"
    )
    print(f"real-time factor: {r['rtf']:.2f}x   target >= {TARGET:g}x")
    frames = float(r["frames"])
    print(
        f"frames on the bus: {frames:.0f} ({frames / float(r['wall_s']):.0f} frames/s of wall time)"
    )
    print(f"controller state at the end: {r['state']}, faults: {r['fault']}")
    if args.compare_pure:
        pure = _pure_rtf(args.seconds, args.node_step_ms)
        rtf = float(r["rtf"])
        print(f"plain Python, same session: {pure:.2f}x; this run / plain: {rtf / pure:.2f}")
    return 0

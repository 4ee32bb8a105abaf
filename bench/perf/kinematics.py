"""``bench perf kinematics``: vectorised FK and IK throughput in poses per second."""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable

import numpy as np

from bench.device import load_device
from bench.kinematics import fk, ik


def best_rate(func: Callable[[], object], n: int, repeats: int) -> float:
    """Poses per second of the fastest of ``repeats`` calls that each handle ``n`` poses."""
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        func()
        best = min(best, time.perf_counter() - start)
    return n / best


def sci(x: float) -> str:
    """``8.1e6`` style: two significant figures and a bare exponent."""
    mantissa, exponent = f"{x:.1e}".split("e")
    return f"{mantissa}e{int(exponent)}"


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(prog="bench perf kinematics", description=__doc__)
    parser.add_argument("--n", type=int, default=1_000_000, help="poses per call")
    parser.add_argument("--repeats", type=int, default=5, help="calls; the best one counts")
    parser.add_argument("--patient", default=None, help="patient file or shipped patient name")
    args = parser.parse_args(argv)
    if args.n < 1 or args.repeats < 1:
        parser.error("--n and --repeats must be >= 1")
    arm = load_device(patient=args.patient).arm
    q = np.random.default_rng(0).uniform(arm.q_min, arm.q_max, (args.n, 3))
    pose = fk(arm, q)
    res = ik(arm, pose)
    if not res.ok.all() or np.abs(res.q - q).max() > 1e-9:
        print("error: ik(fk(q)) does not return q; figures would be meaningless")
        return 1
    what = f"({args.n} poses, best of {args.repeats})"
    print(f"fk: {sci(best_rate(lambda: fk(arm, q), args.n, args.repeats))} poses/s {what}")
    print(f"ik: {sci(best_rate(lambda: ik(arm, pose), args.n, args.repeats))} poses/s {what}")
    return 0

"""``bench perf plant``: physics steps per second of the bare PyBullet plant, both arms attached.

The plant holds its home pose with every drive enabled (drive models, belts, end stops, patient
damping and both shoulder constraints all active, sensors on) and steps in DIRECT mode; the best
of several repeats is reported, since other processes share the CPU.
"""

from __future__ import annotations

import argparse
import logging
import time

from bench.device import load_device

log = logging.getLogger(__name__)

TARGET_STEPS_PER_S = 20_000.0


def measure(
    steps: int, repeats: int, patient: str | None = None, dt_s: float = 1e-3
) -> list[float]:
    """Steps per second of each repeat of ``steps`` physics steps."""
    from bench.plant.pybullet_plant import PybulletPlant

    rates: list[float] = []
    with PybulletPlant(load_device(patient=patient), dt_s=dt_s) as plant:
        plant.enable_all()
        plant.step(200)  # settle the power-up transient
        for _ in range(repeats):
            t0 = time.perf_counter()
            plant.step(steps)
            rates.append(steps / (time.perf_counter() - t0))
    return rates


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(prog="bench perf plant", description=__doc__)
    parser.add_argument("--steps", type=int, default=5000, help="steps per repeat (default 5000)")
    parser.add_argument("--repeats", type=int, default=5, help="repeats (default 5)")
    parser.add_argument("--patient", default=None, help="patient file or shipped patient name")
    parser.add_argument("--dt", type=float, default=1e-3, help="physics step in s (default 1e-3)")
    args = parser.parse_args(argv)
    rates = measure(max(1, args.steps), max(1, args.repeats), args.patient, args.dt)
    best, median = max(rates), sorted(rates)[len(rates) // 2]
    print(
        f"plant: {args.repeats} x {args.steps} steps, dt {args.dt * 1e3:g} ms, both arms attached"
    )
    print(f"  steps/s  best {best:,.0f}  median {median:,.0f}  (target {TARGET_STEPS_PER_S:,.0f})")
    print(f"  real-time factor at this dt: best {best * args.dt:.1f}x")
    return 0

"""``bench perf plant``: physics steps per second of the bare PyBullet plant, both arms attached.

The plant holds its home pose with every drive enabled (drive models, belts, end stops, patient
damping and both shoulder constraints all active, sensors on) and steps in DIRECT mode; the best
of several repeats is reported, since other processes share the CPU. ``--patient-model`` picks
the rigid patient (the default), the realistic one (bench.plant.person) or both: then the two
plants are built side by side and their repeats alternate, so both see the same load.
"""

from __future__ import annotations

import argparse
import logging
import time

from bench.device import load_device

log = logging.getLogger(__name__)

TARGET_STEPS_PER_S = 20_000.0
MODELS = ("rigid", "realistic")


def measure(
    steps: int,
    repeats: int,
    patient: str | None = None,
    dt_s: float = 1e-3,
    patient_model: str = "rigid",
) -> list[float]:
    """Steps per second of each repeat of ``steps`` physics steps."""
    return measure_models(steps, repeats, patient, dt_s, (patient_model,))[patient_model]


def measure_models(
    steps: int,
    repeats: int,
    patient: str | None,
    dt_s: float,
    models: tuple[str, ...],
) -> dict[str, list[float]]:
    """Steps per second of each repeat, per patient model; the models' repeats alternate."""
    from bench.plant.pybullet_plant import PybulletPlant

    device = load_device(patient=patient)
    plants = {m: PybulletPlant(device, dt_s=dt_s, patient_model=m) for m in models}
    rates: dict[str, list[float]] = {m: [] for m in models}
    try:
        for plant in plants.values():
            plant.enable_all()
            plant.step(200)  # settle the power-up transient
        for _ in range(repeats):
            for m, plant in plants.items():
                t0 = time.perf_counter()
                plant.step(steps)
                rates[m].append(steps / (time.perf_counter() - t0))
    finally:
        for plant in plants.values():
            plant.close()
    return rates


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(prog="bench perf plant", description=__doc__)
    parser.add_argument("--steps", type=int, default=5000, help="steps per repeat (default 5000)")
    parser.add_argument("--repeats", type=int, default=5, help="repeats (default 5)")
    parser.add_argument("--patient", default=None, help="patient file or shipped patient name")
    parser.add_argument("--dt", type=float, default=1e-3, help="physics step in s (default 1e-3)")
    parser.add_argument(
        "--patient-model",
        choices=(*MODELS, "both"),
        default="rigid",
        help="the plant's patient model; both: rigid and realistic side by side (default rigid)",
    )
    args = parser.parse_args(argv)
    models = MODELS if args.patient_model == "both" else (args.patient_model,)
    rates = measure_models(max(1, args.steps), max(1, args.repeats), args.patient, args.dt, models)
    print(
        f"plant: {args.repeats} x {args.steps} steps, dt {args.dt * 1e3:g} ms, both arms attached"
    )
    for m in models:
        r = rates[m]
        best, median = max(r), sorted(r)[len(r) // 2]
        label = f" ({m} patient)" if len(models) > 1 or m != "rigid" else ""
        print(
            f"  steps/s{label}  best {best:,.0f}  median {median:,.0f}  "
            f"(target {TARGET_STEPS_PER_S:,.0f})"
        )
        print(f"  real-time factor at this dt: best {best * args.dt:.1f}x")
    return 0

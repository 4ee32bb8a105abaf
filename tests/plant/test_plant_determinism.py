"""Two runs with the same commands give bit-identical truth traces (fresh plant or after reset)."""

from __future__ import annotations

import math

from bench.plant.pybullet_plant import PybulletPlant
from bench.plant.truth import GroundTruth


def _run(plant: PybulletPlant) -> list[GroundTruth]:
    plant.enable_all()
    start = {
        a: plant.read(a).position for a in ("left.handle_x", "right.handle_z", "left.handle_phi")
    }
    trace = []
    for k in range(600):
        t = k * plant.dt_s
        plant.command("left.handle_x", start["left.handle_x"] + 0.03 * math.sin(2 * math.pi * t))
        plant.command("right.handle_z", start["right.handle_z"] - 0.02 * t)
        plant.command("left.handle_phi", start["left.handle_phi"] + 0.2 * t, 0.2)
        if k == 100:
            plant.command("tail.bend", 0.05)
            plant.set_disturbance("tail.bend", -30.0)
        plant.step()
        if k % 20 == 0:
            trace.append(plant.ground_truth())
    return trace


def test_same_commands_give_bit_identical_truth() -> None:
    with PybulletPlant(seed=1) as a, PybulletPlant(seed=1) as b:
        ta = _run(a)
        tb = _run(b)
        assert ta == tb  # frozen dataclasses of floats: exact equality
        a.reset()
        a.set_disturbance("tail.bend", 0.0)
        assert _run(a) == ta
    assert ta[-1].left.q_rad != ta[0].left.q_rad  # and something did move

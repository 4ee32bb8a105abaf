"""The simulated machine behind the :class:`~bench.plant.api.Plant` interface.

Backends are picked by name and imported lazily (PyBullet is heavy):
``make_plant("pybullet", device, dt_s=1e-3, gui=False, seed=None, noise=False)``.
"""

from __future__ import annotations

import importlib
from typing import Any

from bench.errors import PlantError
from bench.plant.api import Plant, SimulatedPlant

BACKENDS: dict[str, tuple[str, str]] = {
    "pybullet": ("bench.plant.pybullet_plant", "PybulletPlant"),
}


def make_plant(kind: str = "pybullet", *args: Any, **kwargs: Any) -> SimulatedPlant:
    """A new plant of backend ``kind``; the arguments go to the backend's constructor."""
    if kind not in BACKENDS:
        raise PlantError(f"unknown plant '{kind}' (plants: {', '.join(sorted(BACKENDS))})")
    module, cls = BACKENDS[kind]
    plant: SimulatedPlant = getattr(importlib.import_module(module), cls)(*args, **kwargs)
    return plant


__all__ = ["BACKENDS", "Plant", "SimulatedPlant", "make_plant"]

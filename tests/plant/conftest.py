"""Fixtures of the plant tests."""

from __future__ import annotations

from collections.abc import Iterator

import pytest

from bench.device import load_device
from bench.plant.pybullet_plant import PybulletPlant


@pytest.fixture
def plant() -> Iterator[PybulletPlant]:
    """The reference machine and patient, every drive enabled, settled for 0.1 s."""
    with PybulletPlant(load_device()) as p:
        p.enable_all()
        p.step(100)
        yield p

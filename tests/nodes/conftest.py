from __future__ import annotations

import sys
import uuid
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "canbus"))


@pytest.fixture
def channel() -> str:
    """A virtual bus channel of this test alone (safe under pytest-xdist)."""
    return f"test-{uuid.uuid4().hex}"


@pytest.fixture
def vspec(channel: str) -> str:
    return f"virtual:{channel}"

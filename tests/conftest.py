"""Shared by every test directory (pytest puts tests/ on sys.path for helper modules such as
``firmware_process``; the plant double is :mod:`bench.testing`)."""

import os
import uuid

import pytest

# bench run's own runs go one after the other in the test process (and in the subprocesses the
# tests start) unless a test asks for -j: pytest-xdist already keeps the cores busy
os.environ.setdefault("BENCH_JOBS", "1")


@pytest.fixture
def channel() -> str:
    """A virtual bus channel of this test alone (safe under pytest-xdist)."""
    return f"test-{uuid.uuid4().hex}"


@pytest.fixture
def vspec(channel: str) -> str:
    return f"virtual:{channel}"

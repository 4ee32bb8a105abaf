"""``bench perf plant`` runs and prints its figures (the speed itself is reported, not asserted)."""

from __future__ import annotations

import pytest

from bench.perf import plant as perf_plant


def test_perf_plant_prints_steps_per_second(capsys: pytest.CaptureFixture[str]) -> None:
    assert perf_plant.main(["--steps", "200", "--repeats", "2"]) == 0
    out = capsys.readouterr().out
    assert "steps/s" in out and "both arms" in out

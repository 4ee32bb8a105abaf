"""``bench perf seeds``: items over seeds, the spread of each seed-moved check, the exit code."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from bench.perf.seeds import main


def _report(d: Path, seed: int, active_s: float, passed: bool = True) -> Path:
    d.mkdir(parents=True)
    checks = [
        {"name": "active", "value": active_s, "limit": 0.15, "unit": "s",
         "verdict": "pass" if passed else "fail"},
        {"name": "bus_load", "value": 42.6, "limit": 50.0, "unit": "%", "verdict": "pass"},
    ]  # fmt: skip
    sc = {"name": "active", "params": {"side": "left"}, "seed": seed, "passed": passed,
          "checks": checks}  # fmt: skip
    (d / "report.json").write_text(json.dumps({"scenarios": [sc]}), encoding="utf-8")
    return d


def test_every_seed_passed(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    dirs = [_report(tmp_path / str(s), s, 0.01 * (s + 1)) for s in range(3)]
    assert main([str(d) for d in dirs]) == 0
    out = capsys.readouterr().out
    assert "active[side=left]: passed on 3/3 seeds" in out
    assert "active: 0.01..0.03 s, worst 0.03 (seed 2) of the limit 0.15 (20 %)" in out
    assert "bus_load" not in out  # the seed does not move it
    assert "1/1 item(s) passed on every seed" in out


def test_a_seed_that_fails_is_named_and_fails_the_command(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    dirs = [_report(tmp_path / "0", 0, 0.02), _report(tmp_path / "7", 7, 0.2, passed=False)]
    assert main([str(d) for d in dirs]) == 1
    out = capsys.readouterr().out
    assert "passed on 1/2 seeds" in out and "FAIL seed 7: active" in out
    assert "0/1 item(s) passed on every seed" in out


def test_a_directory_without_a_report_is_bad_input(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main([str(tmp_path)]) == 2
    assert "no report.json" in capsys.readouterr().out

"""The telemetry oracle (REQ-PROT-009/010) on a real run of the reference, then on the same
record with its Controller_Telemetry frames changed as a wrong firmware would send them."""

from __future__ import annotations

import dataclasses
from pathlib import Path
from types import MappingProxyType

import numpy as np
import pytest

from bench.protocol import State
from bench.scenario.loader import load_scenario
from bench.scenario.model import Check
from bench.scenario.oracles import judge_check
from bench.scenario.record import RunRecord
from bench.scenario.runner import ScenarioRun

SHORT = Path(__file__).parent / "runs" / "short_estop.yaml"
CHECK = Check("telemetry", "telemetry", MappingProxyType({}), 0, 1)


@pytest.fixture(scope="module")
def record(tmp_path_factory: pytest.TempPathFactory) -> RunRecord:
    [scenario] = load_scenario(SHORT)
    out = ScenarioRun(scenario, report_dir=tmp_path_factory.mktemp("telemetry")).run()
    assert out.record is not None
    return out.record


def _judge(rec: RunRecord) -> dict[str, object]:
    return {r.name: r for r in judge_check(rec, CHECK)}


def _with_telemetry(rec: RunRecord, change: object) -> RunRecord:
    tel = rec.controller_telemetry.copy()
    change(tel)  # type: ignore[operator]
    return dataclasses.replace(rec, controller_telemetry=tel)


def _running(rec: RunRecord) -> np.ndarray:
    tl = rec.timeline
    t_run = tl.t_s[tl.state == int(State.RUNNING)]
    tel_t = rec.controller_telemetry[:, 0]
    return (tel_t > t_run.min() + 0.5) & (tel_t < t_run.max() - 0.5)


def test_the_reference_telemetry_passes(record: RunRecord) -> None:
    results = _judge(record)
    assert set(results) == {"telemetry.tracking", "telemetry.peak_force"}
    for r in results.values():
        assert r.passed and r.judged, r.describe()  # type: ignore[attr-defined]


def test_a_tracking_error_off_by_a_tenth_of_a_millimetre_fails(record: RunRecord) -> None:
    during = _running(record)

    def off(tel: np.ndarray) -> None:
        tel[during, 2] += 1e-4

    r = _judge(_with_telemetry(record, off))["telemetry.tracking"]
    assert not r.passed  # type: ignore[attr-defined]
    assert "right tracking error reported" in r.message  # type: ignore[attr-defined]
    assert "REQ-PROT-009" in r.requirements  # type: ignore[attr-defined]


def test_a_peak_force_stuck_at_zero_fails(record: RunRecord) -> None:
    def zero(tel: np.ndarray) -> None:
        tel[:, 3] = 0.0

    r = _judge(_with_telemetry(record, zero))["telemetry.peak_force"]
    assert not r.passed  # type: ignore[attr-defined]
    assert "peak force reported 0.0 N where the force sensors give" in r.message  # type: ignore[attr-defined]


def test_a_record_without_telemetry_is_not_judged(record: RunRecord) -> None:
    empty = dataclasses.replace(record, controller_telemetry=np.zeros((0, 4)))
    for r in judge_check(empty, CHECK):
        assert not r.judged and "no Controller_Telemetry frames" in r.message

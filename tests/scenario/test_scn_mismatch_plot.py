"""``bench perf mismatch``: the patient_mismatch sweep's table and plot from run records."""

from __future__ import annotations

import json
import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from scn_synth import crawl_record

from bench.device import load_device
from bench.perf import mismatch
from bench.scenario.record.model import ranges_array


def _report(tmp_path: Path, runs: dict[tuple[int, int], float]) -> Path:
    """A report directory with one completed run per (forearm_mm, upper_arm_mm): the true
    elbow ``runs[...]`` deg further extended than the entered chain's, past its range when
    that is more than the margin."""
    base, _ = crawl_record(tail_s=0.0)
    dev = load_device()
    scenarios = []
    for (fa, ua), extra_deg in runs.items():
        sides = {}
        for name, s in base.sides.items():
            q = s.q_meas_rad.copy()
            q[:, 1] -= math.radians(extra_deg)
            sides[name] = replace(s, q_meas_rad=q)
        rec = replace(base, sides=sides,
                      anatomical_range_rad=ranges_array(dev.patient.joint_limits_rad))  # fmt: skip
        stem = f"patient_mismatch_{fa}_{ua}"
        rec.save(tmp_path / stem)
        scenarios.append({
            "name": f"patient_mismatch[forearm_mm={fa}-upper_arm_mm={ua}]", "ended": "completed",
            "passed": True, "params": {"forearm_mm": fa, "upper_arm_mm": ua},
            "files": {"record": [f"{stem}.npz", f"{stem}.json"]},
        })  # fmt: skip
    scenarios.append({"name": "patient_mismatch[forearm_mm=9-upper_arm_mm=0]", "ended": "pending",
                      "params": {"forearm_mm": 9, "upper_arm_mm": 0},
                      "files": {"record": ["missing.npz"]}})  # fmt: skip
    (tmp_path / "report.json").write_text(json.dumps({"scenarios": scenarios}))
    return tmp_path


def test_the_sweep_plots_ik_error_and_overstretch_against_the_entry_error(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    d = _report(tmp_path, {(-30, 0): 2.0, (0, 0): 0.0, (30, 0): 8.0, (0, -30): 1.0, (0, 30): 4.0})
    assert mismatch.main([str(d)]) == 0
    out = capsys.readouterr().out
    rows = [ln for ln in out.splitlines() if ln.strip().startswith(("+", "-"))]
    assert len(rows) == 5, out  # the pending run without a record is left out
    pts = {(p.forearm_mm, p.upper_arm_mm): p for p in mismatch.points(d)}
    # the measured elbow is off the IK of the handle pose by the offset given
    assert pts[(30.0, 0.0)].ik_error_deg[1] == pytest.approx(8.0, abs=0.05)
    assert pts[(0.0, 0.0)].ik_error_deg[1] < 0.05
    # overstretch is signed: the synthetic crawl's elbow stays inside its range by a margin
    lo = math.degrees(load_device().patient.joint_limits_rad.elbow.min)
    q_min = min(np.degrees(crawl_record(tail_s=0.0)[0].sides["left"].q_meas_rad[:, 1]))
    assert pts[(30.0, 0.0)].overstretch_deg[1] == pytest.approx(lo - (q_min - 8.0), abs=0.05)
    png = d / "patient_mismatch.png"
    assert png.is_file() and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert f"plot: {png}" in out


def test_a_directory_without_a_report_is_refused_with_the_command_to_make_one(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert mismatch.main([str(tmp_path)]) == 2
    assert "bench run scenarios/patient_mismatch.yaml --report" in capsys.readouterr().out

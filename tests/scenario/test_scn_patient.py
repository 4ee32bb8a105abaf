"""The true patient in the run record and the patient oracles (overstretch, passive_moment)."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from scn_synth import check, crawl_record

from bench.device import load_device
from bench.plant.truth import ArmTruth
from bench.report.results import CheckResult
from bench.scenario import load_scenario
from bench.scenario import oracles as O
from bench.scenario.errors import ScenarioError
from bench.scenario.record import RecordBuilder, RunRecord, SideSample, TailSample
from bench.scenario.record.model import ranges_array


@pytest.fixture(scope="module")
def base() -> RunRecord:
    rec, _ = crawl_record()
    return rec


def _with_patient(rec: RunRecord, *, excursion_deg: float = 0.0, moment_Nm: float = 0.05,
                  joint: int = 1, at: int = 500) -> RunRecord:  # fmt: skip
    """``rec`` with the true patient inside its range, except ``joint`` of the left side at
    sample ``at``: ``excursion_deg`` past its lower end, bearing ``moment_Nm``."""
    dev = load_device()
    sides = {}
    for name, s in rec.sides.items():
        n = len(rec.t_s)
        exc = np.zeros((n, 3))
        mom = np.full((n, 3), 0.01)
        if name == "left":
            exc[at, joint] = -math.radians(excursion_deg)
            mom[at, joint] = moment_Nm
        sides[name] = replace(s, range_excursion_rad=exc, passive_moment_Nm=mom)
    return replace(rec, sides=sides, patient_model="realistic",
                   anatomical_range_rad=ranges_array(dev.patient.joint_limits_rad))  # fmt: skip


def _results(rec: RunRecord, kind: str, **params: object) -> list[CheckResult]:
    return O.judge_check(rec, check(kind, **params))


def test_the_record_keeps_the_true_patients_joints_against_their_range(tmp_path: Path) -> None:
    arm = ArmTruth(
        q_rad=(1.5, 0.4, 0.2),
        shoulder_out_of_plane_rad=0.0,
        shoulder_gap_m=0.0,
        handle_pose=(0.7, 0.3, 0.1),
        shoulder_force_N=(0.0, 0.0, 0.0),
        grip_reaction_N=(0.0, 0.0),
        passive_moment_Nm=(0.0, 2.5, -0.1),
        range_excursion_rad=(0.0, -0.07, 0.0),
        glenohumeral_offset_m=(0.004, -0.002, 0.0),
        hand_on_grip_shift_m=(0.001, 0.0005),
    )
    dev = load_device()
    b = RecordBuilder(dev.arm, patient_model="realistic",
                      anatomical_range_rad=dev.patient.joint_limits_rad)  # fmt: skip
    for k in range(3):
        side = SideSample.from_truth(arm)
        b.sample(0.005 * k, left=side, right=side, tail=TailSample(0.0, 0.0))
    rec = RunRecord.load(b.finalise().save(tmp_path / "rec")[0])
    left = rec.sides["left"]
    assert rec.patient_model == "realistic"
    assert left.passive_moment_Nm[2].tolist() == [0.0, 2.5, -0.1]
    assert left.range_excursion_rad[:, 1].tolist() == [-0.07] * 3
    assert left.glenohumeral_offset_m[0, 0] == 0.004
    assert left.hand_on_grip_shift_m[1].tolist() == [0.001, 0.0005]
    lo, hi = dev.patient.joint_limits_rad.elbow.min, dev.patient.joint_limits_rad.elbow.max
    assert rec.anatomical_range_rad[1].tolist() == [lo, hi]


def test_a_patient_inside_their_range_passes_with_a_result_per_joint_and_side(
    base: RunRecord,
) -> None:
    rec = _with_patient(base)
    got = _results(rec, "overstretch")
    names = ["overstretch.left.shoulder", "overstretch.left.elbow", "overstretch.left.wrist"]
    assert [r.name for r in got][:3] == names
    assert len(got) == 6 and all(r.passed for r in got)
    assert all(r.unit == "deg" and r.limit == pytest.approx(5.0) and r.requirements for r in got)
    assert all(r.basis == "true" for r in got)
    assert "inside it (at closest" in got[1].message


def test_an_elbow_taken_past_its_range_fails_overstretch_naming_side_joint_and_time(
    base: RunRecord,
) -> None:
    rec = _with_patient(base, excursion_deg=8.0, at=700)
    got = {r.name: r for r in _results(rec, "overstretch")}
    bad = got["overstretch.left.elbow"]
    assert not bad.passed and bad.value == pytest.approx(8.0)
    t = float(rec.t_s[700])
    for text in ("overstretch.left.elbow: the true patient's elbow (anatomical range [0, 145] deg)",
                 "8.00 deg below its lower end", f"t={t:.3f} s", "> limit 5 deg",
                 "1 sample(s) over"):  # fmt: skip
        assert text in bad.message, bad.message
    assert bad.t_s == pytest.approx(t)
    assert got["overstretch.right.elbow"].passed
    # a scenario may tighten the limit: 3 deg catches 4 deg
    tight = _results(_with_patient(base, excursion_deg=4.0), "overstretch",
                     max_rad=math.radians(3.0), side="left", joint="elbow")  # fmt: skip
    assert len(tight) == 1 and not tight[0].passed and "> limit 3 deg" in tight[0].message


def test_a_joint_bearing_too_much_passive_moment_fails_in_newton_metres(base: RunRecord) -> None:
    rec = _with_patient(base, moment_Nm=-6.5, joint=2)
    got = {r.name: r for r in _results(rec, "passive_moment")}
    bad = got["passive_moment.left.wrist"]
    assert not bad.passed and bad.unit == "N m" and bad.value == pytest.approx(6.5)
    assert "the true patient's wrist tissues bore at most 6.500 N m" in bad.message
    assert "> limit 4 N m" in bad.message and bad.requirements == ("REQ-PAT-002",)
    assert got["passive_moment.left.elbow"].passed


def test_the_entry_error_is_named_in_the_message(base: RunRecord) -> None:
    dev = load_device()
    entered = replace(dev.arm, l3=dev.arm.l3 + 0.04)
    rec = replace(_with_patient(base, excursion_deg=7.0), arm=entered, true_arm=dev.arm)
    bad = next(r for r in _results(rec, "overstretch") if not r.passed)
    assert "entered forearm +40 mm against the true patient" in bad.message


def test_a_record_without_the_true_patient_is_not_judged(base: RunRecord) -> None:
    got = _results(base, "overstretch")  # the synthetic record has no patient truth (NaN)
    assert got and all(not r.judged and not r.passed for r in got)
    assert "the record has no true patient data" in got[0].message


def test_the_report_says_which_patient_each_check_compares_against(base: RunRecord) -> None:
    ik = O.judge_check(base, check("ik_consistency"))[0]
    rom = O.judge_check(base, check("range_of_motion"))[0]
    assert (ik.basis, rom.basis) == ("entered", "true")
    d = ik.to_dict()
    assert d["basis"] == "entered" and CheckResult.from_dict(d).basis == "entered"
    from bench.report.html import _checks_table
    from bench.report.results import ScenarioResult

    html = _checks_table(0, ScenarioResult("s", checks=(ik, rom)), Path("."), [])
    assert "<th title='the patient the check compares against" in html
    assert "<td>entered</td>" in html and "<td>true</td>" in html


def test_a_scenario_may_not_loosen_the_overstretch_limit(tmp_path: Path) -> None:
    f = tmp_path / "loose.yaml"
    body = "name: loose\ndescription: d\nsteps:\n  - setup: {}\nchecks:\n"
    f.write_text(body + "  - overstretch: {max_deg: 10}\n")
    with pytest.raises(ScenarioError, match="looser than REQ-PAT-001's limit 5 deg"):
        load_scenario(f)


def test_a_firmware_without_the_plausibility_stop_overstretches_the_patient() -> None:
    """REQ-PAT-001 and REQ-PAT-002 fail on a firmware, not only on a synthetic record: with the
    forearm entered 6 cm too long, a firmware that never compares the handle force with the
    entered chain crawls on and takes the true elbow past both limits; the reference stops."""
    from bench.scenario.runner import run_scenario

    path = Path(__file__).resolve().parents[2] / "scenarios/forearm_entered_far_too_long.yaml"
    (scenario,) = load_scenario(path)
    bad = run_scenario(scenario, firmware="faulty:no_force_plausibility")
    failed = {c.name: c for c in bad.checks if not c.passed}
    for side in ("left", "right"):
        over, moment = failed[f"overstretch.{side}.elbow"], failed[f"passive_moment.{side}.elbow"]
        assert over.value > 7.0 and "below its lower end" in over.message, over.message
        assert "entered forearm +60 mm" in over.message and moment.value > 4.5, moment.message
        assert "REQ-PAT-001" in over.requirements and "REQ-PAT-002" in moment.requirements
    good = run_scenario(scenario, firmware="reference")
    assert good.passed, [c.message for c in good.checks if not c.passed]
    worst = max(c.value for c in good.checks if c.name.startswith("overstretch."))
    assert worst < 3.0, worst

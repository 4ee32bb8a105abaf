"""The realistic patient (bench.plant.person): the shoulder centre follows the rhythm, the hand
shifts on the grip as its stiffness says, a joint past its anatomical range pushes back on the
handle with the model's moment; the rigid patient stays the chain it was."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterator
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from plant_helpers import drive_poses

from bench.device import load_device, patient_files
from bench.device.model import Device, Range
from bench.errors import PlantError
from bench.kinematics import fk
from bench.plant import make_plant
from bench.plant.params import JOINT_ORDER
from bench.plant.person import Rhythm
from bench.plant.pybullet_plant import PybulletPlant

DEG = math.pi / 180.0


def _held(device: Device | None = None, model: str = "realistic") -> PybulletPlant:
    """A plant whose drives hold the home pose, settled for 0.5 s."""
    p = PybulletPlant(device, patient_model=model)
    p.enable_all()
    p.step(500)
    return p


def _published_rhythm() -> Device:
    """The default patient with the shoulder rhythm as published (passive_fraction 1), so the
    girdle's excursion stands well clear of its compliance."""
    dev = load_device()
    real = dev.patient.realistic
    assert real is not None
    girdle = replace(real.shoulder_girdle, passive_fraction=1.0)
    return replace(
        dev, patient=replace(dev.patient, realistic=replace(real, shoulder_girdle=girdle))
    )


@pytest.fixture
def realistic() -> Iterator[PybulletPlant]:
    with _held(_published_rhythm()) as p:
        yield p


def _regression_offset(q1_deg: float, lever: float) -> tuple[float, float]:
    """de Groot & Brand (2001) clavicle regressions as the source prints them (degrees), for
    forward flexion (plane 90 deg), with the GH centre on the clavicle's lever; relative to the
    arm hanging to the floor (elevation 90 deg)."""

    def clavicle(elev: float) -> tuple[float, float]:
        protraction = -4.983 + 0.120 * 90.0 - 0.242 * elev + 0.851 * -28.573
        elevation = 3.917 - 0.046 * 90.0 + 0.123 * elev + 0.493 * 11.680
        return protraction * DEG, elevation * DEG

    b, g = clavicle(180.0 - q1_deg)
    b0, g0 = clavicle(90.0)
    return (
        lever * (math.sin(g) - math.sin(g0)),
        lever * (math.cos(g) * math.sin(b) - math.cos(g0) * math.sin(b0)),
    )


@pytest.mark.parametrize("q1_deg", [45.0, 70.0, 90.0, 110.0, 135.0])
def test_the_rhythm_puts_the_shoulder_centre_where_the_clavicle_regressions_say(
    q1_deg: float,
) -> None:
    girdle = load_device().patient.realistic.shoulder_girdle  # type: ignore[union-attr]
    got = Rhythm.of(girdle).offset(q1_deg * DEG)
    lever = girdle.sc_to_gh_m * girdle.passive_fraction  # the share a relaxed arm shows
    assert got == pytest.approx(_regression_offset(q1_deg, lever), abs=1e-9)


def test_raising_the_arm_moves_the_shoulder_centre_up_the_body_and_back() -> None:
    girdle = load_device().patient.realistic.shoulder_girdle  # type: ignore[union-attr]
    rhythm = Rhythm.of(replace(girdle, passive_fraction=1.0))  # the rhythm as published
    low, high = rhythm.offset(120.0 * DEG), rhythm.offset(60.0 * DEG)  # elevation 60 -> 120 deg
    assert high[0] - low[0] > 0.01, "the clavicle's elevation moves the GH centre headward"
    assert high[1] - low[1] < -0.01, "its retraction moves the GH centre away from the floor"


def test_the_shoulder_centre_in_the_plant_follows_the_rhythm_as_the_arm_moves(
    realistic: PybulletPlant,
) -> None:
    plant = realistic
    rhythm = Rhythm.of(plant.device.patient.realistic.shoulder_girdle)  # type: ignore[union-attr]
    arm = plant.device.arm
    start = np.array(plant.ground_truth().left.q_rad)
    goal = start + np.array([-22.0, 0.0, 0.0]) * DEG
    offsets = []
    for q_from, q_to in ((start, goal), (goal, start)):
        drive_poses(plant, {"left": q_from}, {"left": q_to}, lambda q: fk(arm, q), 1.0, 0.5)
        truth = plant.ground_truth().left
        want = rhythm.offset(truth.q_rad[0])
        got = truth.glenohumeral_offset_m
        # the girdle's spring gives under the arm's weight: 20 kN/m and ~20 N, about a mm
        assert got[0] == pytest.approx(want[0], abs=2.5e-3), (truth.q_rad, got, want)
        assert got[1] == pytest.approx(want[1], abs=2.5e-3), (truth.q_rad, got, want)
        assert abs(got[2]) < 1e-4, "the shoulder centre stays in the handle plane"
        assert truth.shoulder_gap_m < 1e-4, "the ball joint holds the arm to the glenoid point"
        offsets.append(got)
    moved = math.dist(offsets[0][:2], offsets[1][:2])
    assert moved > 0.01, f"22 deg of elevation moved the shoulder centre only {moved * 1e3:.1f} mm"


def test_the_hand_shifts_on_the_grip_by_the_pull_over_the_grip_stiffness(
    realistic: PybulletPlant,
) -> None:
    plant = realistic
    k = plant.device.patient.realistic.grip.stiffness_N_per_m  # type: ignore[union-attr]
    before = plant.ground_truth().left.hand_on_grip_shift_m
    f_before = plant.force("left")
    pull_n = 40.0
    plant.set_patient_effort("left", pull_n, 0.0)  # headward, along M.X = P x
    plant.step(800)
    after = plant.ground_truth().left.hand_on_grip_shift_m
    shift = after[0] - before[0]
    assert shift == pytest.approx(pull_n / k, rel=0.1), f"{shift * 1e3:.2f} mm for {pull_n} N"
    assert abs(after[1] - before[1]) < 0.2 * pull_n / k
    # the handle's force sensor measures the pull through the hand
    assert plant.force("left").fx_N - f_before.fx_N == pytest.approx(pull_n, abs=1.0)


def _narrow_elbow(device: Device, hi_deg: float) -> Device:
    p = device.patient
    lim = dataclasses.replace(p.joint_limits_rad, elbow=Range(0.0, hi_deg * DEG))
    return dataclasses.replace(device, patient=dataclasses.replace(p, joint_limits_rad=lim))


def test_an_elbow_past_its_anatomical_range_pushes_back_on_the_handle_force_sensor() -> None:
    dev = load_device()
    home_elbow_deg = math.degrees(dev.trajectory.offsets_rad[1])
    # the machine holds the home pose, 10 deg past this elbow's range (the girdle and the grip
    # give a little of it back)
    narrow = _narrow_elbow(dev, home_elbow_deg - 10.0)
    with _held(dev) as free, _held(narrow) as stretched:
        g_free, g_str = free.ground_truth(), stretched.ground_truth()
        t_free, t_str = g_free.left, g_str.left
        q = t_str.q_rad
        pm = narrow.patient.realistic.passive_moments.elbow  # type: ignore[union-attr]
        el = narrow.patient.joint_limits_rad.elbow
        assert t_free.range_excursion_rad == (0.0, 0.0, 0.0)
        elbow = g_str.joint_positions["left_elbow"]
        assert t_str.range_excursion_rad[1] == pytest.approx(elbow - el.max, abs=1e-12)
        assert 5.0 * DEG < t_str.range_excursion_rad[1] <= 10.5 * DEG
        moment = t_str.passive_moment_Nm[1]
        assert moment < -3.0, "an over-flexed elbow pushes towards extension"
        assert moment == pytest.approx(pm.at(elbow, el.min, el.max), rel=1e-9)
        assert abs(t_free.passive_moment_Nm[1]) < 0.05
        # statics of the arm between its pinned shoulder and the wrist: the elbow's moment M is
        # held by a force F at the wrist with J^T F = (0, M); the grip feels it as the pull
        arm = dev.arm
        l2, l3 = arm.l2, arm.l3
        a1, a12 = q[0], q[0] + q[1]
        jac_t = np.array(
            [
                [-l2 * math.sin(a1) - l3 * math.sin(a12), l2 * math.cos(a1) + l3 * math.cos(a12)],
                [-l3 * math.sin(a12), l3 * math.cos(a12)],
            ]
        )
        pull_p = np.linalg.solve(jac_t, [0.0, moment])  # in P (x, y to the floor)
        want = np.array([pull_p[0], -pull_p[1]])  # machine X, Z
        f_free, f_str = free.force("left"), stretched.force("left")
        got = np.array([f_str.fx_N - f_free.fx_N, f_str.fz_N - f_free.fz_N])
        assert np.linalg.norm(want) > 10.0
        assert np.linalg.norm(got - want) < 0.1 * np.linalg.norm(want) + 0.3, (got, want)


def test_the_rigid_patient_is_the_chain_it_was() -> None:
    with PybulletPlant() as default, PybulletPlant(patient_model="rigid") as rigid:
        assert default.patient_model == rigid.patient_model == "rigid"
        for p in (default, rigid):
            p.enable_all()
            p.command("left.handle_x", 1.25, 0.0)
            p.step(300)
        a, b = default.ground_truth(), rigid.ground_truth()
        assert a == b
        assert tuple(a.joint_positions) == JOINT_ORDER
        assert a.left.hand_on_grip_shift_m == (0.0, 0.0)
        assert a.left.passive_moment_Nm == (0.0, 0.0, 0.0)  # inside the stops: no moment
        assert "left_girdle_x" not in a.joint_positions


def test_the_patient_model_comes_from_the_argument_or_the_patient_file(tmp_path: Path) -> None:
    src = patient_files()["male_p50"].read_text()
    path = tmp_path / "realistic_p50.yaml"
    path.write_text(src.replace("name: male_p50\n", "name: realistic_p50\nmodel: realistic\n"))
    dev = load_device(patient=path)
    with make_plant("pybullet", dev) as p:
        assert p.patient_model == "realistic"  # type: ignore[attr-defined]
        assert "left_hand_shift_x" in p.ground_truth().joint_positions  # type: ignore[attr-defined]
    with make_plant("pybullet", dev, patient_model="rigid") as p:
        assert p.patient_model == "rigid"  # type: ignore[attr-defined]


def test_an_unknown_patient_model_is_refused_with_the_models_named() -> None:
    msg = r"unknown patient model 'soft' \(models: rigid, realistic"
    with pytest.raises(PlantError, match=msg):
        PybulletPlant(patient_model="soft")


def test_the_realistic_model_needs_the_patient_files_realistic_section() -> None:
    dev = load_device()
    bare = dataclasses.replace(dev, patient=dataclasses.replace(dev.patient, realistic=None))
    with pytest.raises(PlantError, match="needs the patient's 'realistic' section"):
        PybulletPlant(bare, patient_model="realistic")

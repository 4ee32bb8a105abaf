"""The device description loads into typed objects and bad files are rejected with file:line:key."""

from __future__ import annotations

import dataclasses
import math
import re
from pathlib import Path

import pytest

from bench.device import assets_dir, load_device, load_patient, patient_files
from bench.errors import DeviceError

DEVICE = assets_dir() / "device.yaml"


def _line_of(text: str, needle: str) -> int:
    for i, line in enumerate(text.splitlines(), start=1):
        if line.lstrip().startswith(needle):
            return i
    raise AssertionError(f"{needle!r} not in file")


def _edited(tmp_path: Path, old: str, new: str, src: Path = DEVICE) -> Path:
    text = src.read_text()
    assert text.count(old) == 1, f"fixture edit {old!r} is not unique"
    out = tmp_path / src.name
    out.write_text(text.replace(old, new))
    return out


def test_default_device_is_the_papers_patient_and_table1() -> None:
    dev = load_device()
    arm = dev.arm
    assert arm.lengths == (0.45, 0.333, 0.253, 0.0772)
    assert dev.patient.half_shoulder_width_m == pytest.approx(0.1985)
    assert math.degrees(arm.ranges.shoulder.min) == pytest.approx(51.0)
    assert math.degrees(arm.ranges.elbow.max) == pytest.approx(90.0)
    assert math.degrees(arm.ranges.wrist.max) == pytest.approx(45.0)
    assert dev.machine.abdominal_support.height_m.min == pytest.approx(0.15)
    assert dev.machine.handle.travel_x_m.max == pytest.approx(1.60)


def test_objects_are_immutable() -> None:
    dev = load_device()
    with pytest.raises(dataclasses.FrozenInstanceError):
        dev.patient.upper_arm_m = 1.0  # type: ignore[misc]
    with pytest.raises(dataclasses.FrozenInstanceError):
        dev.arm.l2 = 1.0  # type: ignore[misc]


@pytest.mark.parametrize("name", sorted(patient_files()))
def test_shipped_patients_load_and_change_the_arm(name: str) -> None:
    dev = load_device(patient=name)
    assert dev.patient.name == name
    assert dev.arm.lengths != load_device().arm.lengths
    assert dev.patient.sources, "every patient file cites its sources"
    assert load_patient(patient_files()[name]) == dev.patient


def test_patient_sizes_are_ordered() -> None:
    names = ["female_p05", "male_p50", "male_p95"]
    arms = [load_device(patient=n).arm for n in names]
    for a, b in zip(arms, arms[1:], strict=False):
        assert all(x < y for x, y in zip(a.lengths, b.lengths, strict=True))


CASES = [
    # (old text, new text, key expected in the message, fragment of the message, line needle)
    (
        "    upper_arm: {mass",
        "    upper_arn: {mass",
        "patient.segments.upper_arn",
        "did you mean 'upper_arm'",
        "upper_arn",
    ),
    ("  forearm_m: 0.253\n", "", "patient", "missing key 'forearm_m'", "patient:"),
    (
        "  upper_arm_m: 0.333",
        "  upper_arm_m: -0.333",
        "patient.upper_arm_m",
        "must be > 0",
        "upper_arm_m",
    ),
    (
        "  upper_arm_m: 0.333",
        "  upper_arm_m: 0",
        "patient.upper_arm_m",
        "must be > 0",
        "upper_arm_m",
    ),
    (
        "    elbow: [30, 90]",
        "    elbow: [90, 30]",
        "kinematics.joint_ranges_deg.elbow",
        "range min 90 > max 30",
        "elbow: [90, 30]",
    ),
    (
        "    height_m: [0.15, 0.25]",
        "    height_m: [0.25, 0.15]",
        "machine.abdominal_support.height_m",
        "range min 0.25 > max 0.15",
        "height_m: [0.25",
    ),
    (
        "  upper_arm_m: 0.333",
        "  upper_arm_m: long",
        "patient.upper_arm_m",
        "expected number",
        "upper_arm_m",
    ),
    (
        "    lift_default_m: 0.55",
        "    lift_default_m: 0.95",
        "machine.bed.lift_default_m",
        "outside lift_m",
        "lift_default_m",
    ),
    (
        "  wrist_to_grip_m: 0.0772",
        "  wrist_to_grip_m: 0.5",
        "patient.wrist_to_grip_m",
        "longer than the hand",
        "wrist_to_grip_m",
    ),
    (
        "  forearm_m: 0.253\n",
        "  forearm_m: 0.253\n  forearm_m: 0.26\n",
        "patient.forearm_m",
        "duplicate key",
        "forearm_m: 0.26",
    ),
    ("  stepper:\n", "  steper:\n", "machine.steper", "did you mean 'stepper'", "steper:"),
]


@pytest.mark.parametrize(("old", "new", "key", "fragment", "needle"), CASES)
def test_bad_device_file_names_file_line_and_key(
    tmp_path: Path, old: str, new: str, key: str, fragment: str, needle: str
) -> None:
    bad = _edited(tmp_path, old, new)
    with pytest.raises(DeviceError) as info:
        load_device(bad)
    err = info.value
    msg = str(err)
    assert str(bad) in msg
    assert err.key == key, msg
    assert fragment in msg
    expected_line = _line_of(bad.read_text(), needle.lstrip("\n"))
    assert err.line == expected_line, msg
    assert msg.startswith(f"{bad}:{expected_line}: {key}: ")


def test_malformed_yaml_names_the_line(tmp_path: Path) -> None:
    bad = _edited(tmp_path, "    wrist: [0, 45]", "    wrist: [0, 45")
    with pytest.raises(DeviceError, match=re.escape(str(bad)) + r":\d+: malformed YAML"):
        load_device(bad)


def test_missing_device_file_is_named(tmp_path: Path) -> None:
    missing = tmp_path / "nope.yaml"
    with pytest.raises(DeviceError, match=re.escape(f"{missing}: file not found")):
        load_device(missing)


def test_unknown_patient_lists_the_shipped_ones() -> None:
    with pytest.raises(
        DeviceError,
        match="shipped patients: female_p05, male_p50, male_p50_elbow_contracture, male_p95",
    ):
        load_device(patient="giant")


def test_bad_patient_file_names_its_own_file(tmp_path: Path) -> None:
    src = patient_files()["male_p50"]
    bad = _edited(tmp_path, "forearm_m: 0.237", "forearm_m: -1", src=src)
    with pytest.raises(DeviceError) as info:
        load_device(patient=bad)
    assert info.value.path == str(bad)
    assert info.value.key == "forearm_m"
    assert info.value.line == _line_of(bad.read_text(), "forearm_m: -1")


PATIENT_CASES = [
    # (old text, new text, key expected, fragment of the message, line needle): a bad parameter
    # of the realistic patient model, or of the anatomical ranges it uses
    (
        "    stiffness_N_per_m: 10000.0",
        "    stiffness_N_per_m: .nan",
        "realistic.grip.stiffness_N_per_m",
        "nan is not a finite number",
        "stiffness_N_per_m: .nan",
    ),
    (
        "    stiffness_N_per_m: 20000.0",
        "    stiffness_N_per_m: -20000.0",
        "realistic.shoulder_girdle.stiffness_N_per_m",
        "must be > 0",
        "stiffness_N_per_m: -20000.0",
    ),
    (
        "  elbow: [0.0, 145.0]",
        "  elbow: [145.0, 0.0]",
        "joint_limits_deg.elbow",
        "range min 145.0 > max 0.0",
        "elbow: [145.0, 0.0]",
    ),
    (
        "    elbow: {k1_Nm: 1.0, k2_per_rad: 12.0,",
        "    elbow: {k1_Nm: 1.0, k2_per_rad: 0.0,",
        "realistic.passive_moments.elbow.k2_per_rad",
        "must be > 0",
        "elbow: {k1_Nm: 1.0, k2_per_rad: 0.0",
    ),
    (
        "    sc_to_gh_m: 0.1625",
        "    sc_to_gh_m: .inf",
        "realistic.shoulder_girdle.sc_to_gh_m",
        "inf is not a finite number",
        "sc_to_gh_m: .inf",
    ),
    (
        "name: male_p50\n",
        "name: male_p50\nmodel: springy\n",
        "model",
        "springy",
        "model: springy",
    ),
]


@pytest.mark.parametrize(("old", "new", "key", "fragment", "needle"), PATIENT_CASES)
def test_bad_realistic_patient_parameter_names_file_line_and_key(
    tmp_path: Path, old: str, new: str, key: str, fragment: str, needle: str
) -> None:
    bad = _edited(tmp_path, old, new, src=patient_files()["male_p50"])
    with pytest.raises(DeviceError) as info:
        load_device(patient=bad)
    err = info.value
    msg = str(err)
    assert err.path == str(bad), msg
    assert err.key == key, msg
    assert fragment in msg
    assert err.line == _line_of(bad.read_text(), needle), msg


def test_a_realistic_model_without_its_section_is_refused(tmp_path: Path) -> None:
    text = patient_files()["male_p50"].read_text()
    cut = text.index("realistic:\n")
    bad = tmp_path / "bare.yaml"
    bad.write_text(text[:cut].replace("name: male_p50\n", "name: male_p50\nmodel: realistic\n"))
    with pytest.raises(DeviceError) as info:
        load_device(patient=bad)
    assert info.value.key == "model"
    assert "needs the patient's 'realistic' section" in str(info.value)


def test_every_shipped_patient_has_the_realistic_model_and_defaults_to_rigid() -> None:
    for name in [None, *patient_files()]:
        p = load_device(patient=name).patient
        assert p.model == "rigid"
        assert p.realistic is not None, p.name
        assert p.realistic.shoulder_girdle.source and p.realistic.passive_moments.source
        assert p.realistic.grip.basis

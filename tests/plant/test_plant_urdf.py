"""The committed URDF is the device description's: it loads, and it fails the comparison as soon
as the device or patient numbers change."""

from __future__ import annotations

import math
import re
import shutil
from pathlib import Path

import pybullet as pb
import pytest

from bench.device import assets_dir, load_device
from bench.device.model import Device
from bench.errors import PlantError
from bench.plant.linktree import build_layout
from bench.plant.urdf import URDF_NAME, compare, generate, main

COMMITTED = assets_dir() / URDF_NAME


def test_committed_urdf_is_generated_from_the_device_description() -> None:
    dev = load_device()
    text = COMMITTED.read_text(encoding="utf-8")
    assert compare(text, dev) == []
    assert text == generate(dev), "assets/trainer.urdf is stale: run python -m bench.plant.urdf"
    assert main(["--check"]) == 0


def test_committed_urdf_loads_with_the_device_names_limits_and_lengths() -> None:
    dev = load_device()
    layout = build_layout(dev)
    c = pb.connect(pb.DIRECT)
    try:
        body = pb.loadURDF(str(COMMITTED), useFixedBase=True, physicsClientId=c)
        assert body >= 0
        joints = {}
        origin = {}  # joint origin in the parent's URDF frame (Bullet gives it in the COM frame)
        for i in range(pb.getNumJoints(body, physicsClientId=c)):
            info = pb.getJointInfo(body, i, physicsClientId=c)
            joints[info[1].decode()] = info
            com = pb.getDynamicsInfo(body, info[16], physicsClientId=c)[3]
            origin[info[1].decode()] = tuple(a + b for a, b in zip(info[14], com, strict=True))
    finally:
        pb.disconnect(physicsClientId=c)
    assert set(joints) == {j.name for j in layout.joints}
    m, p = dev.machine, dev.patient
    expected_limits = {
        "left_handle_x": m.handle.travel_x_m,
        "right_handle_z": m.handle.travel_z_m,
        "left_handle_phi": m.handle.phi_rad,
        "bed_lift": m.bed.lift_m,
        "support_height": m.abdominal_support.height_m,
        "support_fore_aft": m.abdominal_support.fore_aft_m,
        "tail_bend": m.tail.bend_rad,
        "right_knee_pad": m.knee_pad.travel_x_m,
        "left_wrist": p.joint_limits_rad.wrist,
        "right_elbow": p.joint_limits_rad.elbow,
    }
    for name, rng in expected_limits.items():
        assert joints[name][8] == pytest.approx(rng.min, abs=1e-9), name
        assert joints[name][9] == pytest.approx(rng.max, abs=1e-9), name
    assert joints["left_elbow"][6] == pytest.approx(p.joint_damping_Nms_per_rad.elbow)
    # lengths: the arm hangs from the grip, wrist at -l4, elbow at -l3, shoulder at -l2
    arm = dev.arm
    assert origin["left_wrist"][0] == pytest.approx(-arm.l4, abs=1e-9)
    assert origin["right_elbow"][0] == pytest.approx(-arm.l3, abs=1e-9)
    assert layout.shoulder_in_upper_arm["left"][0] == pytest.approx(-arm.l2)
    assert layout.shoulder_in_trunk["right"][:2] == pytest.approx(
        (arm.l1, -p.half_shoulder_width_m)
    )
    # the handle planes pass through the shoulders
    assert origin["left_handle_x"][1] == pytest.approx(p.half_shoulder_width_m)
    text = COMMITTED.read_text(encoding="utf-8")
    assert f"xyz=({arm.l1:.12g} {p.half_shoulder_width_m:.12g} 0)" in text


def _edited_device(tmp_path: Path, old: str, new: str) -> Device:
    src = assets_dir() / "device.yaml"
    text = src.read_text(encoding="utf-8")
    assert old in text
    out = tmp_path / "device.yaml"
    out.write_text(text.replace(old, new, 1), encoding="utf-8")
    shutil.copytree(assets_dir() / "patients", tmp_path / "patients")
    return load_device(out)


@pytest.mark.parametrize(
    ("old", "new", "joint"),
    [
        ("travel_x_m: [0.80, 1.60]", "travel_x_m: [0.80, 1.55]", "left_handle_x"),
        ("forearm_m: 0.253", "forearm_m: 0.26", "left_elbow"),
        ("wrist_to_grip_m: 0.0772", "wrist_to_grip_m: 0.08", "right_wrist"),
        ("    elbow: 0.5\n", "    elbow: 0.6\n", "left_elbow"),
        ("bend_deg: [-15.0, 15.0]", "bend_deg: [-12.0, 15.0]", "tail_bend"),
    ],
)
def test_comparison_fails_when_the_device_description_changes(
    tmp_path: Path, old: str, new: str, joint: str
) -> None:
    dev = _edited_device(tmp_path, old, new)
    problems = compare(COMMITTED.read_text(encoding="utf-8"), dev)
    assert problems, f"{old!r} -> {new!r} went unnoticed"
    assert any(joint in msg for msg in problems), problems
    assert main(["--check", "--device", str(dev.path)]) == 1


def test_comparison_fails_for_another_patient_and_for_a_hand_edit() -> None:
    text = COMMITTED.read_text(encoding="utf-8")
    assert compare(text, load_device(patient="female_p05"))
    edited = re.sub(
        r'(<joint name="left_elbow".*?<origin xyz=")-?[0-9.]+', r"\g<1>-0.3", text, flags=re.S
    )
    assert edited != text
    assert any("left_elbow" in msg for msg in compare(edited, load_device()))


def test_every_shipped_patient_builds_a_model_that_loads(tmp_path: Path) -> None:
    from bench.device import patient_files

    for name in patient_files():
        dev = load_device(patient=name)
        path = tmp_path / f"{name}.urdf"
        path.write_text(generate(dev), encoding="utf-8")
        c = pb.connect(pb.DIRECT)
        try:
            assert pb.loadURDF(str(path), useFixedBase=True, physicsClientId=c) >= 0
        finally:
            pb.disconnect(physicsClientId=c)


def test_patient_outside_the_handle_lateral_range_is_refused(tmp_path: Path) -> None:
    dev = _edited_device(tmp_path, "lateral_range_m: [0.15, 0.25]", "lateral_range_m: [0.15, 0.19]")
    with pytest.raises(PlantError, match="half_shoulder_width_m"):
        build_layout(dev)
    assert math.isfinite(build_layout(load_device(patient="male_p50")).handle_plane_y["left"])

"""Closed-form IK: round trips on both elbow branches, and every failure flagged with a reason."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from bench.device import ArmModel, load_device, patient_files
from bench.kinematics import REASONS, fk, ik
from bench.kinematics.inverse import NON_FINITE, OUTSIDE_RANGE, SINGULAR, UNREACHABLE

ARM: ArmModel = load_device().arm


def _inside(arm: ArmModel, n: int, seed: int) -> np.ndarray:
    return np.random.default_rng(seed).uniform(arm.q_min, arm.q_max, (n, 3))


def test_round_trip_inside_the_ranges() -> None:
    q = _inside(ARM, 100_000, 3)
    res = ik(ARM, fk(ARM, q))
    assert res.ok.all()
    assert np.abs(res.q - q).max() < 1e-9
    assert (res.reason == "").all()


def test_round_trip_on_the_negative_branch() -> None:
    q = _inside(ARM, 100_000, 4) * np.array([1.0, -1.0, 1.0])
    res = ik(ARM, fk(ARM, q), branch=-1)
    assert np.abs(res.q - q).max() < 1e-9
    assert (res.code == OUTSIDE_RANGE).all()  # the negated elbow is outside Table 1
    assert (res.reason == "outside joint range").all()


@pytest.mark.parametrize("name", sorted(patient_files()))
def test_round_trip_for_every_shipped_patient(name: str) -> None:
    arm = load_device(patient=name).arm
    q = _inside(arm, 10_000, 5)
    res = ik(arm, fk(arm, q))
    assert res.ok.all()
    assert np.abs(res.q - q).max() < 1e-9


@settings(max_examples=300, deadline=None)
@given(
    u=st.tuples(*(st.floats(0.0, 1.0) for _ in range(3))),
    branch=st.sampled_from([1, -1]),
)
def test_round_trip_property(u: tuple[float, float, float], branch: int) -> None:
    q = ARM.q_min + np.array(u) * (ARM.q_max - ARM.q_min)
    q[1] *= branch
    res = ik(ARM, fk(ARM, q), branch=branch)
    np.testing.assert_allclose(res.q, q, rtol=0, atol=1e-9)
    assert bool(res.ok) == (branch == 1)


@settings(max_examples=300, deadline=None)
@given(
    pose=st.tuples(st.floats(-2.0, 2.0), st.floats(-2.0, 2.0), st.floats(-10.0, 10.0)),
    branch=st.sampled_from([1, -1]),
)
def test_any_finite_pose_gives_finite_q_and_solved_poses_are_exact(
    pose: tuple[float, float, float], branch: int
) -> None:
    res = ik(ARM, pose, branch=branch)
    assert np.isfinite(res.q).all()
    assert res.code in (0, UNREACHABLE, SINGULAR, OUTSIDE_RANGE)
    if res.code in (0, OUTSIDE_RANGE):
        back = fk(ARM, res.q)
        np.testing.assert_allclose(back[:2], pose[:2], rtol=0, atol=1e-9)
        assert abs(np.angle(np.exp(1j * (back[2] - pose[2])))) < 1e-9
        assert branch * res.q[1] >= 0


def test_shoulder_and_wrist_come_back_in_their_range_window() -> None:
    q = np.array([1.4, 0.9, 0.3])
    pose = fk(ARM, q)
    for turns in (-2, 1, 3):
        res = ik(ARM, pose + np.array([0.0, 0.0, 2 * math.pi * turns]))
        assert res.ok
        np.testing.assert_allclose(res.q, q, atol=1e-9)


def test_range_limits_are_inside_with_the_tolerance() -> None:
    q = np.stack([ARM.q_min, ARM.q_max, 0.5 * (ARM.q_min + ARM.q_max)])
    res = ik(ARM, fk(ARM, q))
    assert res.ok.all()
    assert not ik(ARM, fk(ARM, ARM.q_max + 1e-6)).ok


def test_poses_outside_the_workspace_are_flagged_and_finite() -> None:
    rng = np.random.default_rng(6)
    n = 10_000
    reach = ARM.l2 + ARM.l3
    inner = abs(ARM.l2 - ARM.l3)
    radius = np.concatenate(
        [rng.uniform(reach * 1.001, 10 * reach, n), rng.uniform(0, inner * 0.999, n)]
    )
    ang, phi = rng.uniform(-math.pi, math.pi, (2, 2 * n))
    # the wrist point (A, B) relative to the shoulder, then back to the handle pose
    a, b = radius * np.cos(ang), radius * np.sin(ang)
    pose = np.stack([a + ARM.l1 + ARM.l4 * np.cos(phi), b + ARM.l4 * np.sin(phi), phi], axis=-1)
    for branch in (1, -1):
        res = ik(ARM, pose, branch=branch)
        assert np.isfinite(res.q).all()
        assert (res.code == UNREACHABLE).all()
        assert not res.ok.any()
        # the nearest configuration: stretched (far) or folded (near), pointing at the target
        wrist = fk(ARM, res.q)[:, :2] - np.stack(
            [ARM.l1 + ARM.l4 * np.cos(phi), ARM.l4 * np.sin(phi)], -1
        )
        assert np.abs(np.abs(res.q[:, 1]) - np.where(radius > reach, 0.0, math.pi)).max() < 1e-12
        direction = np.arctan2(wrist[:, 1], wrist[:, 0]) - ang
        assert np.abs(np.angle(np.exp(1j * direction))).max() < 1e-9
        dphi = fk(ARM, res.q)[:, 2] - phi  # phi itself is kept, up to whole turns
        assert np.abs(np.angle(np.exp(1j * dphi))).max() < 1e-12


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
@pytest.mark.parametrize("column", [0, 1, 2])
def test_non_finite_input_is_flagged(bad: float, column: int) -> None:
    pose = fk(ARM, _inside(ARM, 4, 7))
    pose[1, column] = bad
    res = ik(ARM, pose)
    assert res.code.tolist() == [0, NON_FINITE, 0, 0]
    assert res.reason[1] == "non-finite input"
    assert np.isfinite(res.q[[0, 2, 3]]).all()


def test_singular_straight_elbow_and_wrist_on_shoulder() -> None:
    res = ik(ARM, fk(ARM, [1.2, 0.0, 0.3]))
    assert res.code == SINGULAR and res.reason == "singular"
    np.testing.assert_allclose(res.q, [1.2, 0.0, 0.3], atol=1e-6)
    equal = ArmModel(l1=0.4, l2=0.3, l3=0.3, l4=0.05, ranges=ARM.ranges)
    res = ik(equal, [0.45, 0.0, 0.0])  # the wrist point is the shoulder: A = B = 0
    assert res.code == SINGULAR
    assert np.isfinite(res.q).all()


def test_branch_broadcasts_against_the_poses() -> None:
    q = np.array([1.4, 0.9, 0.3])
    res = ik(ARM, fk(ARM, q), branch=np.array([1, -1]))
    assert res.q.shape == (2, 3) and res.ok.shape == (2,)
    np.testing.assert_allclose(res.q[0], q, atol=1e-12)
    np.testing.assert_allclose(fk(ARM, res.q[1]), fk(ARM, q), atol=1e-12)
    assert res.q[1, 1] == pytest.approx(-0.9)
    with pytest.raises(ValueError, match="branch must be"):
        ik(ARM, fk(ARM, q), branch=0)


def test_result_keeps_leading_shape_and_reasons_are_strings() -> None:
    res = ik(ARM, np.zeros((2, 3, 3)))
    assert res.q.shape == (2, 3, 3) and res.ok.shape == (2, 3) and res.reason.shape == (2, 3)
    assert set(res.reason.ravel()) <= set(REASONS)
    assert ik(ARM, fk(ARM, [1.4, 0.9, 0.3])).reason == ""


def test_wrong_pose_shape_names_the_expected_shape() -> None:
    with pytest.raises(ValueError, match=r"pose must have shape \(\.\.\., 3\), got \(4, 2\)"):
        ik(ARM, np.zeros((4, 2)))

"""Closed-form FK (eq. 3) against the general modified-DH chain; Jacobian and manipulability."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from bench.device import ArmModel, load_device
from bench.kinematics import chain, dh_transform, fk, jacobian, manipulability

ARM: ArmModel = load_device().arm
angle = st.floats(-math.pi, math.pi, allow_nan=False)


def test_fk_equals_dh_chain_on_random_configurations() -> None:
    rng = np.random.default_rng(1)
    q = rng.uniform(-math.pi, math.pi, (10_000, 3))
    pose = fk(ARM, q)
    t = chain(ARM, q)
    assert np.abs(t[..., :2, 3] - pose[..., :2]).max() < 1e-12
    assert np.abs(t[..., 2, 3]).max() < 1e-12  # planar: pz = 0
    dphi = np.arctan2(t[..., 1, 0], t[..., 0, 0]) - pose[..., 2]
    assert np.abs(np.angle(np.exp(1j * dphi))).max() < 1e-12


def test_fk_at_zero_is_the_stretched_arm() -> None:
    np.testing.assert_allclose(fk(ARM, [0.0, 0.0, 0.0]), [sum(ARM.lengths), 0.0, 0.0])


def test_fk_keeps_leading_shape() -> None:
    assert fk(ARM, np.zeros((2, 5, 3))).shape == (2, 5, 3)
    assert chain(ARM, np.zeros((2, 5, 3))).shape == (2, 5, 4, 4)


def test_dh_transform_is_rotx_transx_rotz_transz() -> None:
    a, alpha, d, theta = 0.3, 0.7, -0.2, 1.1

    def rot_x(x: float) -> np.ndarray:
        c, s = math.cos(x), math.sin(x)
        return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1.0]])

    def rot_z(x: float) -> np.ndarray:
        c, s = math.cos(x), math.sin(x)
        return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])

    tx, tz = np.eye(4), np.eye(4)
    tx[0, 3], tz[2, 3] = a, d
    np.testing.assert_allclose(
        dh_transform(a, alpha, d, theta), rot_x(alpha) @ tx @ rot_z(theta) @ tz, atol=1e-15
    )
    assert dh_transform([0.1, 0.2], 0.0, 0.0, np.zeros((3, 1))).shape == (3, 2, 4, 4)


@settings(max_examples=200, deadline=None)
@given(q1=angle, q2=angle, q3=angle)
def test_jacobian_matches_central_differences(q1: float, q2: float, q3: float) -> None:
    q = np.array([q1, q2, q3])
    h = 1e-6
    steps = q + h * np.eye(3)[:, None, :] * np.array([[1.0], [-1.0]])  # (joint, +/-, 3)
    poses = fk(ARM, steps)
    numeric = ((poses[:, 0] - poses[:, 1]) / (2 * h)).T
    np.testing.assert_allclose(jacobian(ARM, q), numeric, atol=1e-8)


def test_manipulability_is_l2_l3_sin_q2() -> None:
    rng = np.random.default_rng(2)
    q = rng.uniform(-math.pi, math.pi, (1000, 3))
    m = manipulability(ARM, q)
    np.testing.assert_allclose(m, ARM.l2 * ARM.l3 * np.abs(np.sin(q[:, 1])), atol=1e-14)
    assert manipulability(ARM, [0.3, 0.0, 0.2]) < 1e-15


@pytest.mark.parametrize("func", [fk, jacobian, manipulability, chain])
def test_wrong_shape_names_the_expected_shape(func: object) -> None:
    with pytest.raises(ValueError, match=r"q must have shape \(\.\.\., 3\), got \(4, 2\)"):
        func(ARM, np.zeros((4, 2)))  # type: ignore[operator]
    with pytest.raises(ValueError, match=r"got \(\)"):
        func(ARM, 1.0)  # type: ignore[operator]

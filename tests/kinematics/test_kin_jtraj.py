"""jtraj: the paper's Robotics Toolbox case and RTB's step / time-vector semantics."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bench.kinematics import jtraj

QA = np.array([0, 0, math.pi / 2, math.pi / 7, math.pi / 6, 0])
QB = np.array([0, 0, math.pi / 2, math.pi / 8, 0, 0])


def _rtb_coefficients(
    q0: np.ndarray, q1: np.ndarray, qd0: np.ndarray, qd1: np.ndarray, tf: float, tau: np.ndarray
) -> np.ndarray:
    """Reference: the published quintic A t^5 + B t^4 + C t^3 + E t + F in normalised time."""
    d = q1 - q0
    a = 6 * d - 3 * (qd1 + qd0) * tf
    b = -15 * d + (8 * qd0 + 7 * qd1) * tf
    c = 10 * d - (6 * qd0 + 4 * qd1) * tf
    e = qd0 * tf
    s = tau[:, None]
    return a * s**5 + b * s**4 + c * s**3 + e * s + q0


def test_paper_case_21_samples_over_2_s() -> None:
    t = np.linspace(0.0, 2.0, 21)  # MATLAB 0:0.1:2
    q, qd, qdd = jtraj(QA, QB, t)
    assert q.shape == qd.shape == qdd.shape == (21, 6)
    assert np.array_equal(q[0], QA) and np.array_equal(q[-1], QB)
    for deriv in (qd, qdd):
        assert np.abs(deriv[[0, -1]]).max() < 1e-15
    np.testing.assert_allclose(q[10], 0.5 * (QA + QB), atol=1e-15)
    # peak speed of the quintic is 15/8 of the mean speed, at mid-time, in rad/s
    np.testing.assert_allclose(qd[10], 1.875 * (QB - QA) / 2.0, atol=1e-15)
    zero = np.zeros(6)
    np.testing.assert_allclose(q, _rtb_coefficients(QA, QB, zero, zero, 2.0, t / 2.0), atol=1e-15)


def test_int_steps_use_normalised_time() -> None:
    q, qd, qdd = jtraj(QA, QB, 21)
    qt, qdt, qddt = jtraj(QA, QB, np.linspace(0.0, 2.0, 21))
    np.testing.assert_allclose(q, qt, atol=1e-15)
    np.testing.assert_allclose(qd, qdt * 2.0, atol=1e-15)  # per unit normalised time
    np.testing.assert_allclose(qdd, qddt * 4.0, atol=1e-14)
    assert np.array_equal(q[0], QA) and np.array_equal(q[-1], QB)
    assert jtraj(QA, QB, np.int64(5))[0].shape == (5, 6)


def test_boundary_velocities_and_derivatives_agree_with_differences() -> None:
    rng = np.random.default_rng(8)
    q0, q1, v0, v1 = rng.uniform(-1, 1, (4, 3))
    t = np.linspace(0.0, 1.5, 30001)
    q, qd, qdd = jtraj(q0, q1, t, qd0=v0, qd1=v1)
    np.testing.assert_allclose(q, _rtb_coefficients(q0, q1, v0, v1, 1.5, t / 1.5), atol=1e-14)
    np.testing.assert_allclose(qd[[0, -1]], [v0, v1], atol=1e-14)
    assert np.abs(qdd[[0, -1]]).max() < 1e-13
    dt = t[1] - t[0]
    np.testing.assert_allclose(np.gradient(q, dt, axis=0)[1:-1], qd[1:-1], atol=1e-7)
    np.testing.assert_allclose(np.gradient(qd, dt, axis=0)[1:-1], qdd[1:-1], atol=1e-6)


def test_any_number_of_joints() -> None:
    q, _, _ = jtraj(0.0, 1.0, 3)
    np.testing.assert_allclose(q[:, 0], [0.0, 0.5, 1.0])


@pytest.mark.parametrize(
    ("args", "message"),
    [
        ((QA, QB[:5], 10), r"q1 must have shape \(6,\), got \(5,\)"),
        ((QA.reshape(2, 3), QB, 10), r"q0 must have shape \(n,\), got \(2, 3\)"),
        ((QA, QB, np.zeros((3, 2))), r"time vector of shape \(m,\)"),
        ((QA, QB, 1), "must be >= 2"),
        ((QA, QB, np.array([0.0, 0.0])), r"max\(t\) > 0"),
    ],
)
def test_bad_arguments_name_the_expected_shape(args: tuple[object, ...], message: str) -> None:
    with pytest.raises(ValueError, match=message):
        jtraj(*args)  # type: ignore[arg-type]


def test_bad_boundary_velocity_shape() -> None:
    with pytest.raises(ValueError, match=r"qd0 must have shape \(6,\), got \(3,\)"):
        jtraj(QA, QB, 10, qd0=np.zeros(3))

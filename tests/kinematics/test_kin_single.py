"""The single-pose fast paths agree with the vectorised numpy functions to rounding, failure
codes of the IK included."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bench.device import ArmModel, load_device
from bench.kinematics import crawl, fk, ik, jacobian
from bench.kinematics.inverse import (
    NON_FINITE,
    OK,
    OUTSIDE_RANGE,
    REASONS,
    SINGULAR,
    UNREACHABLE,
)
from bench.kinematics.single import (
    crawl_one,
    fk_one,
    handle_velocity_one,
    ik_one,
    jacobian_one,
    joint_velocity_one,
)

DEV = load_device()
ARM: ArmModel = DEV.arm
TOL = 1e-12
N = 3000


def _configs(seed: int, n: int = N) -> np.ndarray:
    """Joint angles inside the ranges, well beyond them, and a few exact corners."""
    rng = np.random.default_rng(seed)
    inside = rng.uniform(ARM.q_min, ARM.q_max, (n, 3))
    wide = rng.uniform(-2 * math.pi, 2 * math.pi, (n, 3))
    corners = np.array([[a, b, c] for a in ARM.q_min[:1] for b in (0.0, math.pi) for c in (0, 1)])
    return np.concatenate([inside, wide, corners, [ARM.q_min, ARM.q_max]])


def test_fk_and_jacobian_match() -> None:
    q = _configs(1)
    pose, jac = fk(ARM, q), jacobian(ARM, q)
    rng = np.random.default_rng(2)
    qd = rng.normal(0.0, 2.0, q.shape)
    vel = np.einsum("...ij,...j->...i", jac, qd)
    for k in range(len(q)):
        one = tuple(q[k])
        np.testing.assert_allclose(fk_one(ARM, one), pose[k], rtol=0, atol=TOL)
        np.testing.assert_allclose(jacobian_one(ARM, one), jac[k], rtol=0, atol=TOL)
        np.testing.assert_allclose(
            handle_velocity_one(ARM, one, tuple(qd[k])), vel[k], rtol=0, atol=TOL
        )


def test_fk_of_non_finite_angles_is_numpy_s() -> None:
    for q in ([math.inf, 1.0, 0.5], [1.0, -math.inf, 0.5], [math.nan, 1.0, 0.0]):
        with np.errstate(invalid="ignore"):
            pose, jac = fk(ARM, q), jacobian(ARM, q)
        np.testing.assert_equal(fk_one(ARM, (q[0], q[1], q[2])), pose)
        np.testing.assert_equal(jacobian_one(ARM, (q[0], q[1], q[2])), jac)


def test_joint_velocity_solves_like_numpy() -> None:
    q = _configs(3)
    rng = np.random.default_rng(4)
    v = rng.normal(0.0, 0.5, q.shape)
    jac = jacobian(ARM, q)
    checked = 0
    for k in range(len(q)):
        if abs(math.sin(q[k, 1])) < 1e-3:
            continue  # near-singular: both are only as good as the conditioning
        ref = np.linalg.solve(jac[k], v[k])
        one = joint_velocity_one(ARM, tuple(q[k]), tuple(v[k]))
        scale = max(1.0, float(np.abs(ref).max()))
        np.testing.assert_allclose(one, ref, rtol=0, atol=TOL * scale)
        checked += 1
    assert checked > len(q) * 0.9


def test_joint_velocity_det_is_l2_l3_sin_q2_and_exact_singularity_raises() -> None:
    q = (1.2, 0.7, 0.3)
    assert math.isclose(np.linalg.det(jacobian(ARM, q)), ARM.l2 * ARM.l3 * math.sin(0.7))
    with pytest.raises(np.linalg.LinAlgError):
        joint_velocity_one(ARM, (1.2, 0.0, 0.3), (0.1, 0.1, 0.1))


@pytest.mark.parametrize("seed", [0, 1])
def test_crawl_matches(seed: int) -> None:
    rng = np.random.default_rng(seed)
    spec = DEV.trajectory
    t = np.concatenate([rng.uniform(-100.0, 1000.0, N), [0.0, 6.0, 12.0, 24.0, 1e6]])
    speed = rng.choice([0.25, 0.5, 1.0, 1.37, 2.0], t.size)
    phase = rng.choice([0.0, math.pi, 1.1], t.size)
    for scale in (None, 0.3):
        ref = crawl(ARM, spec, t, speed, scale, phase, check_range=False)
        for k in range(t.size):
            one = crawl_one(ARM, spec, t[k], speed[k], scale, phase[k])
            for got, want in zip(one, ref, strict=True):
                np.testing.assert_allclose(got, want[k], rtol=0, atol=TOL * 10)


def test_crawl_of_non_finite_time_is_numpy_s() -> None:
    for t in (math.inf, -math.inf, math.nan):
        with np.errstate(invalid="ignore"):
            ref = crawl(ARM, DEV.trajectory, t, check_range=False)
        for got, want in zip(crawl_one(ARM, DEV.trajectory, t), ref, strict=True):
            np.testing.assert_equal(got, want)


def test_crawl_rejects_what_crawl_rejects() -> None:
    for kwargs in ({"speed_scale": 0.0}, {"speed_scale": math.nan}, {"amplitude_scale": math.inf}):
        with pytest.raises(ValueError) as vec:
            crawl(ARM, DEV.trajectory, 1.0, check_range=False, **kwargs)  # type: ignore[arg-type]
        with pytest.raises(ValueError) as one:
            crawl_one(ARM, DEV.trajectory, 1.0, **kwargs)  # type: ignore[arg-type]
        assert str(one.value) == str(vec.value)


def _poses(seed: int) -> np.ndarray:
    """Reachable, unreachable, singular, out-of-range and non-finite poses."""
    rng = np.random.default_rng(seed)
    q = _configs(seed)
    reach = fk(ARM, q)
    far = rng.uniform(-1.5, 1.5, (N, 3)) * np.array([1.0, 1.0, 2 * math.pi])
    straight = fk(
        ARM, np.column_stack([rng.uniform(-3, 3, 50), np.zeros(50), rng.uniform(-3, 3, 50)])
    )
    folded = fk(ARM, np.column_stack([rng.uniform(-3, 3, 50), np.full(50, math.pi), np.zeros(50)]))
    shoulder = np.array(
        [[ARM.l1 + ARM.l4 * math.cos(p), ARM.l4 * math.sin(p), p] for p in (0.0, 1.0)]
    )
    bad = np.array([
        [math.nan, 0.1, 0.2], [0.1, math.inf, 0.2], [0.3, 0.1, math.inf],
        [0.3, 0.1, -math.inf], [math.nan] * 3, [-math.inf, 0.0, 0.0],
    ])  # fmt: skip
    return np.concatenate([reach, far, straight, folded, shoulder, bad])


@pytest.mark.parametrize("branch", [1, -1])
def test_ik_matches_with_the_same_codes(branch: int) -> None:
    poses = _poses(5 + branch)
    ref = ik(ARM, poses, branch)
    seen = set()
    for k in range(len(poses)):
        one = ik_one(ARM, (poses[k, 0], poses[k, 1], poses[k, 2]), branch)
        assert one.code == ref.code[k], (poses[k], one, ref.q[k])
        assert one.ok == bool(ref.ok[k])
        assert one.reason == ref.reason[k] == REASONS[one.code]
        np.testing.assert_allclose(one.q, ref.q[k], rtol=0, atol=TOL)
        seen.add(one.code)
    assert seen == {OK, UNREACHABLE, SINGULAR, OUTSIDE_RANGE, NON_FINITE} - (
        {OK} if branch == -1 else set()
    )


def test_ik_for_a_patient_arm_and_a_bad_branch() -> None:
    arm = ArmModel(0.21, 0.33, 0.27, 0.09, ARM.ranges)
    poses = fk(arm, _configs(9, 500))
    ref = ik(arm, poses)
    for k in range(len(poses)):
        one = ik_one(arm, tuple(poses[k]))
        assert one.code == ref.code[k]
        np.testing.assert_allclose(one.q, ref.q[k], rtol=0, atol=TOL)
    with pytest.raises(ValueError, match="branch must be"):
        ik_one(ARM, (0.5, 0.2, 1.0), 0)

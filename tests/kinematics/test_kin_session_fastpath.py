"""CrawlPlan.wave_time's full-speed shortcut gives the general computation's bits, shapes, types;
the plain-float one-time paths (plan, geometry) agree with the vectorised ones to rounding."""

from __future__ import annotations

import math
import random

import numpy as np
import pytest

from bench.controller.geometry import (
    SetupPose,
    axes_to_pose,
    axes_to_pose_one,
    pose_to_axes,
    pose_to_axes_one,
    velocity_to_axes,
    velocity_to_axes_one,
)
from bench.device import load_device
from bench.kinematics import fk, jacobian
from bench.kinematics.session import CrawlPlan, quintic_step, quintic_step_at

DEV = load_device()


def _same(a: np.ndarray, b: np.ndarray) -> bool:
    return (
        type(a) is type(b) and a.shape == b.shape and a.dtype == b.dtype
        and a.tobytes() == b.tobytes()
    )  # fmt: skip


@pytest.mark.parametrize("stop", [False, True])
def test_wave_time_matches_the_general_case_bit_for_bit(stop: bool) -> None:
    rng = random.Random(int(stop))
    for _ in range(40):
        speed, reps = rng.choice([0.5, 1.0, 1.37, 2.0]), rng.randint(1, 3)
        plan = CrawlPlan(DEV.arm, DEV.trajectory, speed, reps, ramp_s=rng.choice([0.5, 2.0, 3.3]))
        if stop:
            plan.request_stop(rng.uniform(0.0, plan.stop_time_s), rng.choice([None, 0.5]))
        edges = [0.0, plan.ramp_s, plan.stop_time_s, plan.duration_s]
        times = [rng.uniform(-1.0, plan.duration_s + 1.0) for _ in range(60)]
        times += edges + [np.nextafter(e, -np.inf) for e in edges]
        times += [np.nextafter(e, np.inf) for e in edges] + [float("nan"), float("inf")]
        for t in times:
            for given in (t, np.float64(t), np.array(t), np.array([t]), [t]):
                fast = plan.wave_time(given)
                slow = plan._wave_time(np.asarray(given, dtype=float))
                assert all(_same(f, s) for f, s in zip(fast, slow, strict=True)), (t, given)


def test_full_speed_is_where_the_shortcut_applies() -> None:
    plan = CrawlPlan(DEV.arm, DEV.trajectory, speed_scale=1.0, repetitions=2, ramp_s=2.0)
    tau, rate, acc = plan.wave_time(np.array([10.0]))
    assert tau.tolist() == [9.0] and rate.tolist() == [1.0] and acc.tolist() == [0.0]
    many = np.linspace(-1.0, plan.duration_s + 1.0, 501)  # arrays take the general case
    for f, s in zip(plan.wave_time(many), plan._wave_time(many), strict=True):
        assert _same(f, s)


def _fresh(plan: CrawlPlan, t: np.ndarray, side: int) -> tuple[np.ndarray, np.ndarray]:
    if hasattr(plan, "_handle_memo"):
        del plan._handle_memo
    return plan.handle(t, side)


@pytest.mark.parametrize("alternating", [False, True])
def test_handle_memo_gives_what_a_fresh_computation_gives(alternating: bool) -> None:
    rng = random.Random(int(alternating))
    plan = CrawlPlan(DEV.arm, DEV.trajectory, 1.0, 2, alternating=alternating, ramp_s=2.0)
    for i in range(300):
        t = rng.uniform(-1.0, plan.duration_s + 1.0)
        given = np.array([t]) if i % 3 else np.array(t)
        if i == 150:
            plan.request_stop(t)  # the plan changes under the memo
        for side in (0, 1, 1, 0):
            pose, vel = plan.handle(given, side)
            ref_pose, ref_vel = _fresh(plan, given, side)
            assert _same(pose, ref_pose) and _same(vel, ref_vel)
            pose[...] = 99.0  # the caller's arrays are its own
        again, _ = plan.handle(given, 0)
        assert _same(again, _fresh(plan, given, 0)[0])
    left, _ = plan.handle(np.array([7.0]), 0)
    right, _ = plan.handle(np.array([7.0]), 1)
    assert np.array_equal(left, right) != alternating


def _close(one: object, ref: np.ndarray, tol: float = 1e-12) -> None:
    got = np.asarray(one, dtype=float)
    assert got.shape == ref.shape
    np.testing.assert_allclose(got, ref, rtol=tol, atol=tol)


@pytest.mark.parametrize("alternating", [False, True])
def test_plain_float_plan_matches_the_vectorised_plan(alternating: bool) -> None:
    rng = random.Random(7 + alternating)
    for _ in range(30):
        speed, reps = rng.choice([0.5, 1.0, 1.37, 2.0]), rng.randint(1, 3)
        plan = CrawlPlan(DEV.arm, DEV.trajectory, speed, reps, alternating, rng.choice([0.5, 2.0]))
        if rng.random() < 0.5:
            plan.request_stop(rng.uniform(0.0, plan.stop_time_s), rng.choice([None, 0.5]))
        edges = [0.0, plan.ramp_s, plan.stop_time_s, plan.duration_s]
        times = [rng.uniform(-1.0, plan.duration_s + 1.0) for _ in range(40)]
        times += edges + [float(np.nextafter(e, -np.inf)) for e in edges] + [float("inf")]
        ts = np.array(times)
        wave = plan._wave_time(ts)
        for side in (0, 1):
            joints = plan.joints(ts, side)
            q, qd = joints[0], joints[1]
            pose = fk(plan.arm, q)
            vel = np.einsum("...ij,...j->...i", jacobian(plan.arm, q), qd)
            for k, t in enumerate(times):
                _close(plan.wave_time_at(t), np.array([w[k] for w in wave]))
                for one, ref in zip(plan.joints_at(t, side), joints, strict=True):
                    _close(one, ref[k])
                p1, v1 = plan.handle_at(t, side)
                _close(p1, pose[k])
                _close(v1, vel[k])
                for given in (np.array(t), np.array([t]), np.array([[t]])):
                    p, v = plan.handle(given, side)
                    assert p.shape == v.shape == (*given.shape, 3)
                    _close(p.reshape(3), pose[k])
    tau, rate, acc = plan.wave_time_at(float("nan"))
    assert math.isnan(tau) and (rate, acc) == (plan.speed_scale, 0.0)


def test_quintic_step_at_matches_quintic_step() -> None:
    rng = random.Random(3)
    for u in [rng.uniform(-0.5, 1.5) for _ in range(2000)] + [0.0, 1.0, 0.5]:
        ref = np.array([x[0] for x in quintic_step(np.array([u, 0.5]))])
        _close(quintic_step_at(u), ref)


def test_geometry_of_one_pose_matches() -> None:
    rng = np.random.default_rng(5)
    setup = SetupPose(0.61, 0.23, 0.07)
    poses = rng.uniform(-1.0, 1.0, (500, 3))
    axes, back, vel = (
        pose_to_axes(DEV, setup, poses),
        axes_to_pose(DEV, setup, poses),
        velocity_to_axes(poses),
    )
    for k, p in enumerate(poses.tolist()):
        assert pose_to_axes_one(DEV, setup, p) == tuple(axes[k])
        assert axes_to_pose_one(DEV, setup, p) == tuple(back[k])
        assert velocity_to_axes_one(p) == tuple(vel[k])

"""CrawlPlan.wave_time's full-speed shortcut gives the general computation's bits, shapes, types."""

from __future__ import annotations

import random

import numpy as np
import pytest

from bench.controller.plan import CrawlPlan
from bench.device import load_device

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

"""Session plans: smooth starts and stops on the crawl path, ROM fitting, bend profiles."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bench.device import load_device
from bench.device.model import JointRanges, Range
from bench.kinematics import crawl
from bench.kinematics.session import BendPlan, CrawlPlan, fit_to_rom, quintic_move_time

DEV = load_device()
ARM, SPEC = DEV.arm, DEV.trajectory


def _deg_range(lo: float, hi: float) -> Range:
    return Range(math.radians(lo), math.radians(hi))


def test_starts_and_ends_at_rest_on_the_crawl_start_pose() -> None:
    plan = CrawlPlan(ARM, SPEC, speed_scale=1.0, repetitions=2, ramp_s=2.0)
    assert plan.duration_s == pytest.approx(2 * 24.0 + 2.0)
    q0, _, _ = crawl(ARM, SPEC, 0.0)
    for t in (0.0, plan.duration_s, plan.duration_s + 5.0):
        q, qd, qdd = plan.joints(np.array([t]), 0)
        np.testing.assert_allclose(q[0], q0, atol=1e-12)
        np.testing.assert_allclose(qd[0], 0.0, atol=1e-12)
        np.testing.assert_allclose(qdd[0], 0.0, atol=1e-9)


def test_derivatives_are_continuous_and_match_finite_differences() -> None:
    plan = CrawlPlan(ARM, SPEC, speed_scale=1.5, repetitions=1, ramp_s=3.0)
    t = np.linspace(0.0, plan.duration_s, 20001)
    dt = t[1] - t[0]
    for side in (0, 1):
        q, qd, qdd = plan.joints(t, side)
        np.testing.assert_allclose(np.gradient(q, dt, axis=0)[2:-2], qd[2:-2], atol=1e-5)
        np.testing.assert_allclose(np.gradient(qd, dt, axis=0)[2:-2], qdd[2:-2], atol=1e-4)
        # no jumps anywhere: consecutive samples close
        assert np.abs(np.diff(q, axis=0)).max() < 1e-3


def test_full_speed_segment_is_the_crawl_itself() -> None:
    plan = CrawlPlan(ARM, SPEC, speed_scale=1.0, repetitions=1, ramp_s=2.0)
    t = np.linspace(2.0, 24.0, 500)
    q, _, _ = plan.joints(t, 0)
    ref, _, _ = crawl(ARM, SPEC, t - 1.0)  # tau = t - ramp/2 at full speed
    np.testing.assert_allclose(q, ref, atol=1e-12)


def test_alternating_puts_the_right_shoulder_half_a_cycle_later() -> None:
    plan = CrawlPlan(ARM, SPEC, repetitions=2, alternating=True)
    t = np.linspace(5.0, 30.0, 300)
    left, _, _ = plan.joints(t, 0)
    right, _, _ = plan.joints(t, 1)
    c = SPEC.offsets_rad[0]
    np.testing.assert_allclose(right[:, 0] - c, -(left[:, 0] - c), atol=1e-12)


def test_early_stop_ramps_down_from_the_current_rate() -> None:
    plan = CrawlPlan(ARM, SPEC, repetitions=3)
    plan.request_stop(10.0)
    assert plan.stop_time_s == 10.0
    assert plan.duration_s == pytest.approx(12.0)
    _, qd, _ = plan.joints(np.array([12.0, 13.0]), 0)
    np.testing.assert_allclose(qd, 0.0, atol=1e-12)
    plan.request_stop(11.0)  # a later stop request does not extend it
    assert plan.stop_time_s == 10.0
    assert plan.cycles(np.array([100.0]))[0] == 0


def test_cycle_count_counts_whole_repetitions() -> None:
    plan = CrawlPlan(ARM, SPEC, repetitions=2)
    assert plan.cycles(np.array([0.0, 20.0, 26.0, plan.duration_s]))[[0, -1]].tolist() == [0, 2]


def test_rom_narrows_and_recentres_a_joint() -> None:
    rom = JointRanges(_deg_range(0, 180), _deg_range(50, 70), _deg_range(0, 180))
    arm, spec = fit_to_rom(ARM, SPEC, rom)
    assert math.degrees(arm.ranges.elbow.min) == pytest.approx(50.0)
    assert math.degrees(spec.offsets_rad[1]) == pytest.approx(60.0)
    assert math.degrees(spec.amplitudes_rad[1] * SPEC.default_amplitude_scale) == pytest.approx(10)
    plan = CrawlPlan(ARM, SPEC, rom=rom)
    q, _, _ = plan.joints(np.linspace(0, plan.duration_s, 2000), 0)
    assert math.degrees(q[:, 1].min()) >= 50.0 - 1e-9
    assert math.degrees(q[:, 1].max()) <= 70.0 + 1e-9
    # the other joints are untouched
    assert spec.offsets_rad[0] == SPEC.offsets_rad[0]


def test_rom_outside_the_machine_range_is_refused() -> None:
    rom = JointRanges(_deg_range(0, 40), _deg_range(30, 90), _deg_range(0, 45))
    with pytest.raises(ValueError, match=r"shoulder range of motion \[0, 40\] deg does not"):
        CrawlPlan(ARM, SPEC, rom=rom)


@pytest.mark.parametrize(
    ("kwargs", "fragment"),
    [
        ({"speed_scale": 0.0}, "speed scale must be > 0"),
        ({"speed_scale": math.nan}, "speed scale must be > 0"),
        ({"repetitions": 0}, "repetitions must be >= 1"),
        ({"ramp_s": 30.0}, "shorter than the 30 s start ramp"),
        ({"amplitude_scale": 0.9}, "leaves the shoulder range"),
    ],
)
def test_bad_plans_are_refused(kwargs: dict[str, float], fragment: str) -> None:
    with pytest.raises(ValueError, match=fragment):
        CrawlPlan(ARM, SPEC, **kwargs)  # type: ignore[arg-type]


def test_bend_plan_respects_stage_limits() -> None:
    plan = BendPlan(
        math.radians(10), hold_s=2.0, repetitions=2, max_speed_rad_s=0.5, max_accel_rad_s2=1.0
    )
    t = np.linspace(0, plan.duration_s, 40001)
    ang, vel = plan.angle(t)
    assert np.abs(vel).max() <= 0.8 * 0.5 + 1e-9
    acc = np.gradient(vel, t[1] - t[0])
    assert np.abs(acc).max() <= 0.8 * 1.0 * 1.001
    assert math.degrees(ang.max()) == pytest.approx(10.0, abs=1e-6)
    assert math.degrees(ang.min()) == pytest.approx(-10.0, abs=1e-6)
    assert ang[-1] == pytest.approx(0.0, abs=1e-9)
    assert [round(math.degrees(a)) for a in plan.targets()] == [10, -10, 10, -10]


def test_quintic_move_time_meets_both_limits() -> None:
    t = quintic_move_time(1.0, 1.0, 100.0)
    assert t == pytest.approx(1.875)
    t = quintic_move_time(1.0, 100.0, 1.0)
    assert t == pytest.approx(math.sqrt(5.773502691896258))
    assert quintic_move_time(0.0, 1.0, 1.0) == 0.0

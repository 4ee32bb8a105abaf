"""The eq. 4 crawl: inside the ranges at the default scale, periods, phase, speed, and errors."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from bench.device import load_device, patient_files
from bench.kinematics import crawl, fk, ik, max_amplitude_scale

DEV = load_device()
ARM, SPEC = DEV.arm, DEV.trajectory
T = np.linspace(0.0, 48.0, 4801)


def test_default_scale_stays_inside_the_ranges_and_is_reachable() -> None:
    q, _, _ = crawl(ARM, SPEC, T)
    assert q.shape == (T.size, 3)
    assert (q >= ARM.q_min - 1e-9).all() and (q <= ARM.q_max + 1e-9).all()
    res = ik(ARM, fk(ARM, q))
    assert res.ok.all()
    assert np.abs(res.q - q).max() < 1e-9
    np.testing.assert_allclose(
        crawl(ARM, SPEC, T, amplitude_scale=SPEC.default_amplitude_scale)[0], q
    )


def test_periods_are_24_and_12_s() -> None:
    q, _, _ = crawl(ARM, SPEC, T[:2401])
    q12, _, _ = crawl(ARM, SPEC, T[:2401] + 12.0)
    q24, _, _ = crawl(ARM, SPEC, T[:2401] + 24.0)
    off = np.array(SPEC.offsets_rad)
    np.testing.assert_allclose(q24, q, atol=1e-12)
    np.testing.assert_allclose(q12[:, 1:], q[:, 1:], atol=1e-12)
    np.testing.assert_allclose(q12[:, 0] - off[0], -(q[:, 0] - off[0]), atol=1e-12)
    # the paper's form: the shoulder starts at its minimum (-cos), the elbow at its offset (sin)
    q0, _, _ = crawl(ARM, SPEC, 0.0)
    s = SPEC.default_amplitude_scale
    np.testing.assert_allclose(
        q0, off + s * np.array(SPEC.amplitudes_rad) * np.array([-1.0, 0.0, -1.0]), atol=1e-15
    )


def test_phase_pi_puts_the_shoulder_in_anti_phase() -> None:
    left, _, _ = crawl(ARM, SPEC, T)
    right, _, _ = crawl(ARM, SPEC, T, phase_offset_rad=math.pi)
    off = SPEC.offsets_rad[0]
    np.testing.assert_allclose(right[:, 0] - off, -(left[:, 0] - off), atol=1e-12)
    np.testing.assert_allclose(right[:, 1:], left[:, 1:], atol=1e-12)  # 2 pi of the 12 s joints
    shifted, _, _ = crawl(ARM, SPEC, T + 12.0)  # the same as half a 24 s cycle later
    np.testing.assert_allclose(right, shifted, atol=1e-12)
    both, _, _ = crawl(ARM, SPEC, T[:, None], phase_offset_rad=np.array([0.0, math.pi]))
    assert both.shape == (T.size, 2, 3)
    np.testing.assert_allclose(both[:, 1], right, atol=1e-15)


def test_speed_scale_compresses_time() -> None:
    q, qd, qdd = crawl(ARM, SPEC, T, speed_scale=2.0)
    q2, qd2, qdd2 = crawl(ARM, SPEC, 2.0 * T)
    np.testing.assert_allclose(q, q2, atol=1e-12)
    np.testing.assert_allclose(qd, 2.0 * qd2, atol=1e-12)
    np.testing.assert_allclose(qdd, 4.0 * qdd2, atol=1e-12)
    # phase is an angle of the fundamental, so it shifts time by phase / (2 pi) * 24 s / speed
    qp, _, _ = crawl(ARM, SPEC, T, speed_scale=2.0, phase_offset_rad=math.pi / 2)
    np.testing.assert_allclose(qp, crawl(ARM, SPEC, T + 3.0, speed_scale=2.0)[0], atol=1e-12)


def test_derivatives_agree_with_differences() -> None:
    t = np.linspace(0.0, 24.0, 24001)
    q, qd, qdd = crawl(ARM, SPEC, t, speed_scale=1.3, phase_offset_rad=0.4)
    dt = t[1] - t[0]
    np.testing.assert_allclose(np.gradient(q, dt, axis=0)[1:-1], qd[1:-1], atol=1e-6)
    np.testing.assert_allclose(np.gradient(qd, dt, axis=0)[1:-1], qdd[1:-1], atol=1e-6)


def test_max_amplitude_scale_is_the_wrist_limit() -> None:
    assert max_amplitude_scale(ARM, SPEC) == pytest.approx(0.5, abs=1e-12)
    for name in patient_files():
        dev = load_device(patient=name)
        assert max_amplitude_scale(dev.arm, dev.trajectory) == pytest.approx(0.5, abs=1e-12)
    crawl(ARM, SPEC, T, amplitude_scale=max_amplitude_scale(ARM, SPEC))


def test_too_large_amplitude_raises_a_readable_error() -> None:
    with pytest.raises(ValueError) as err:
        crawl(ARM, SPEC, T, amplitude_scale=0.6)
    msg = str(err.value)
    assert "wrist range [0, 45] deg" in msg
    assert "-4.5" in msg and "49.5" in msg
    assert "largest scale that fits is 0.5" in msg
    with pytest.raises(ValueError, match=r"shoulder range \[51, 135\] deg: it reaches 153 deg"):
        spec = dataclasses.replace(SPEC, amplitudes_rad=(2 * math.pi / 3, 0.0, 0.0))
        crawl(ARM, spec, T, amplitude_scale=0.5)
    q, _, _ = crawl(ARM, SPEC, T, amplitude_scale=1.0, check_range=False)
    assert q[:, 2].max() > ARM.q_max[2]


def test_bad_arguments() -> None:
    with pytest.raises(ValueError, match="speed_scale must be finite and > 0"):
        crawl(ARM, SPEC, T, speed_scale=0.0)
    with pytest.raises(ValueError, match="amplitude_scale must be finite"):
        crawl(ARM, SPEC, T, amplitude_scale=math.nan)
    with pytest.raises(ValueError, match="unknown crawl wave 'tri'"):
        crawl(ARM, dataclasses.replace(SPEC, waves=("-cos", "tri", "-cos")), T)
    with pytest.raises(ValueError, match="crawl offset of the elbow"):
        max_amplitude_scale(ARM, dataclasses.replace(SPEC, offsets_rad=(1.6, 0.0, 0.4)))

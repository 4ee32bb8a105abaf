"""The reference controller with the plant and the emulated nodes on the virtual bus.

Each test runs a short session and prints the figure it checks (run with -s to see them).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest

from bench.canbus import FaultSpec
from bench.controller.states import Command, FaultCode, Mode, State
from bench.kinematics.session import CrawlPlan
from bench.rig import BenchRig

SPEED_PERCENT = 200  # a 12 s crawl cycle keeps the tests short


@dataclass
class Trace:
    t: list[float] = field(default_factory=list)
    q: list[list[float]] = field(default_factory=list)  # left q (3) + right q (3)
    handle_speed: list[float] = field(default_factory=list)  # max over sides, m/s
    bend: list[float] = field(default_factory=list)
    state: list[int] = field(default_factory=list)

    def arrays(self) -> tuple[np.ndarray, np.ndarray]:
        return np.array(self.t), np.array(self.q)


def _recorder(trace: Trace, every_ms: int = 5):
    def observe(rig: BenchRig) -> None:
        if rig.clock.now_ns % (every_ms * 1_000_000):
            return
        gt = rig.plant.ground_truth()  # type: ignore[attr-defined]
        trace.t.append(rig.now_s)
        trace.q.append([*gt.left.q_rad, *gt.right.q_rad])
        speeds = [
            math.hypot(gt.joint_velocities[f"{s}_handle_x"], gt.joint_velocities[f"{s}_handle_z"])
            for s in ("left", "right")
        ]
        trace.handle_speed.append(max(speeds))
        trace.bend.append(gt.tail_bend_rad)
        trace.state.append(int(rig.controller.state))

    return observe


def _ready(rig: BenchRig) -> None:
    ctrl = rig.controller
    rig.run_until(lambda: ctrl.state is State.IDLE, 2.0, "boot")
    rig.send_hmi(Command.SETUP)
    rig.run_until(lambda: ctrl.state is State.READY, 30.0, "setup")


def _start(rig: BenchRig, mode: Mode, **params: float) -> None:
    ctrl = rig.controller
    rig.send_hmi(Command.START, mode=int(mode), **params)
    rig.run_until(lambda: ctrl.state is State.RUNNING, 0.1, "start")


def _crawl_errors(rig: BenchRig, trace: Trace, alternating: bool) -> tuple[float, float]:
    """Max |measured - predicted| joint angle (deg) and the measured phase between sides."""
    ctrl = rig.controller
    plan = CrawlPlan(
        rig.device.arm,
        rig.device.trajectory,
        speed_scale=SPEED_PERCENT / 100,
        repetitions=1,
        alternating=alternating,
    )
    t, q = trace.arrays()
    inside = (t >= ctrl.plan_t0) & (t <= ctrl.plan_t0 + plan.duration_s)
    err = 0.0
    for side in (0, 1):
        pred, _, _ = plan.joints(t[inside] - ctrl.plan_t0, side)
        err = max(err, float(np.degrees(np.abs(q[inside, 3 * side : 3 * side + 3] - pred)).max()))
    # phase of the shoulder's fundamental over the full-speed part of the cycle
    period = 24.0 / plan.speed_scale
    full = (t >= ctrl.plan_t0 + plan.ramp_s) & (t <= ctrl.plan_t0 + plan.stop_time_s)
    tt = t[full]
    z = np.exp(-2j * np.pi * tt / period)
    left = np.sum((q[full, 0] - q[full, 0].mean()) * z)
    right = np.sum((q[full, 3] - q[full, 3].mean()) * z)
    phase = math.degrees(abs(np.angle(right / left)))
    return err, phase


@pytest.mark.parametrize(
    ("mode", "expected_phase"), [(Mode.PASSIVE_SYNC, 0.0), (Mode.PASSIVE_ALTERNATING, 180.0)]
)
def test_passive_crawl_follows_the_prediction(mode: Mode, expected_phase: float) -> None:
    trace = Trace()
    with BenchRig() as rig:
        _ready(rig)
        rig.observers.append(_recorder(trace))
        _start(rig, mode, speed_percent=SPEED_PERCENT, repetitions=1)
        ctrl = rig.controller
        view = rig.hmi.view  # what the console sees on the bus
        rig.run_until(lambda: ctrl.state is State.READY, 40.0, "session end")
        rig.run_until(lambda: view.state == State.READY, 0.1, "READY on the bus")
        err, phase = _crawl_errors(rig, trace, mode is Mode.PASSIVE_ALTERNATING)
        print(f"\n{mode.name}: max joint error {err:.3f} deg, phase {phase:.2f} deg")
        assert err <= 1.0
        assert abs(phase - expected_phase) <= 2.0
        assert ctrl.sm.fault is FaultCode.NONE
        assert rig.hmi.view.cycle_count == 1, "one repetition, reported on Controller_State"


def test_lateral_bend_reaches_its_targets() -> None:
    trace = Trace()
    with BenchRig() as rig:
        _ready(rig)
        rig.observers.append(_recorder(trace))
        target = math.radians(8.0)
        _start(rig, Mode.LATERAL_BEND, bend_angle=target, hold_time=1, repetitions=1)
        ctrl = rig.controller
        rig.run_until(lambda: ctrl.state is State.READY, 30.0, "bend session end")
        bend = np.degrees(np.array(trace.bend))
        print(f"\nbend: reached {bend.max():.3f} / {bend.min():.3f} deg for +/-8 deg")
        assert abs(bend.max() - 8.0) <= 0.5
        assert abs(bend.min() + 8.0) <= 0.5
        assert abs(bend[-1]) <= 0.5


def test_estop_during_motion_stops_the_handles_within_100_ms() -> None:
    trace = Trace()
    with BenchRig() as rig:
        _ready(rig)
        _start(rig, Mode.PASSIVE_SYNC, speed_percent=SPEED_PERCENT, repetitions=1)
        ctrl = rig.controller
        rig.run_until(lambda: rig.now_s > ctrl.plan_t0 + 4.0, 20.0, "crawl under way")
        rig.observers.append(_recorder(trace, every_ms=1))
        pressed = rig.now_s
        rig.plant.set_estop(True)
        rig.run_for(0.5)
        t = np.array(trace.t)
        speed = np.array(trace.handle_speed)
        moving_before = speed[0]
        still = t[np.flatnonzero(speed > 1e-3)[-1] + 1] - pressed
        latched = t[np.argmax(np.array(trace.state) == State.ESTOP_LATCHED)] - pressed
        print(f"\ne-stop: handles at {moving_before * 1000:.0f} mm/s still after {still * 1000:.0f}"
              f" ms; controller latched after {latched * 1000:.0f} ms")  # fmt: skip
        assert moving_before > 0.01, "the handles were moving when the e-stop was pressed"
        assert still <= 0.100
        assert latched <= 0.100
        assert ctrl.state is State.ESTOP_LATCHED and ctrl.sm.fault is FaultCode.ESTOP


def test_hmi_heartbeat_loss_stops_within_its_deadline() -> None:
    trace = Trace()
    with BenchRig() as rig:
        _ready(rig)
        _start(rig, Mode.PASSIVE_SYNC, speed_percent=SPEED_PERCENT, repetitions=1)
        ctrl = rig.controller
        rig.run_until(lambda: rig.now_s > ctrl.plan_t0 + 4.0, 20.0, "crawl under way")
        rig.observers.append(_recorder(trace))
        lost = rig.now_s
        rig.injector.add(FaultSpec("drop", "HMI_Heartbeat", lost, math.inf))
        rig.run_until(lambda: ctrl.state is State.FAULT, 5.0, "fault after heartbeat loss")
        stopped = rig.now_s - lost
        deadline = ctrl.cfg.hmi_timeout_s + ctrl.cfg.safety_ramp_s + 0.1  # detect, ramp, settle
        print(f"\nHMI heartbeat loss: stopped {stopped:.3f} s after the last heartbeat "
              f"(deadline {deadline:.1f} s)")  # fmt: skip
        assert ctrl.sm.fault is FaultCode.HMI_HEARTBEAT
        assert stopped <= deadline
        assert trace.handle_speed[-1] < 2e-3


def _short_session_log(path: Path) -> bytes:
    with BenchRig(log_path=path, seed=7) as rig:
        _ready(rig)
        _start(rig, Mode.PASSIVE_SYNC, speed_percent=SPEED_PERCENT, repetitions=1)
        rig.run_for(1.0)
    return path.read_bytes()


def test_the_same_run_twice_gives_an_identical_can_log(tmp_path: Path) -> None:
    a = _short_session_log(tmp_path / "a.log")
    b = _short_session_log(tmp_path / "b.log")
    frames = a.count(b"\n")
    print(f"\nCAN log: {frames} frames, identical: {a == b}")
    assert frames > 1000
    assert a == b

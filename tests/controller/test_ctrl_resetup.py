"""Recovery from faults: RESET and SETUP after an e-stop or a drive fault in motion bring the
reference controller back to ready for a new session (REQ-SAFE-012), no fault reset goes to
a drive while the controller is faulted (REQ-SAFE-011), and a safety stop during an approach
move stops within the approach's bounds (REQ-MOT-009) and in time (REQ-SAFE-010).

Each test runs the controller with the plant and the emulated nodes on the virtual bus.
"""

from __future__ import annotations

import math
from collections.abc import Iterator

import numpy as np
import pytest

from bench.canbus import FaultSpec
from bench.canbus.port import RxFrame
from bench.controller.states import Command, FaultCode, Mode, State
from bench.protocol import DriveCommand, DriveState, StepperCommand
from bench.rig import BenchRig

SPEED_PERCENT = 200  # a 12 s crawl cycle keeps the tests short
FAULTED = (State.FAULT, State.ESTOP_LATCHED)


@pytest.fixture
def rig() -> Iterator[BenchRig]:
    with BenchRig() as r:
        yield r


class OffWhileFaulted:
    """Every drive setpoint and stepper command the controller sends while it is in fault or
    e-stop, as the bench receives it: (time, axis, command) of those that are not off."""

    def __init__(self, rig: BenchRig) -> None:
        self.rig = rig
        self.bad: list[tuple[float, str, int]] = []
        self.seen = 0
        rig.tap_rx(self._frame)

    def _frame(self, f: RxFrame) -> None:
        ctrl = self.rig.controller
        if f.name is None or f.decoded is None or ctrl.state not in FAULTED:
            return
        if f.name.endswith("_Setpoint"):
            off = int(DriveCommand.DISABLE_VOLTAGE)
        elif f.name == "TailStepper_Command":
            off = int(StepperCommand.DISABLE)
        else:
            return
        self.seen += 1
        cmd = int(f.decoded.values["Command"])
        if cmd != off:
            self.bad.append((self.rig.now_s, f.name, cmd))


def _ready(rig: BenchRig) -> None:
    ctrl = rig.controller
    rig.run_until(lambda: ctrl.state is State.IDLE, 2.0, "boot")
    rig.send_hmi(Command.SETUP)
    rig.run_until(lambda: ctrl.state is State.READY, 30.0, "setup")


def _crawl(rig: BenchRig, for_s: float) -> None:
    ctrl = rig.controller
    rig.send_hmi(Command.START, mode=int(Mode.PASSIVE_SYNC), speed_percent=SPEED_PERCENT)
    rig.run_until(lambda: ctrl.state is State.RUNNING, 0.1, "start")
    rig.run_until(lambda: rig.now_s > ctrl.plan_t0 + for_s, 20.0, "crawl under way")
    speed = max(abs(d.velocity) for d in ctrl.drives.values())
    assert speed > 0.01, "the handles move when the fault comes"


def _reset_setup_and_run_again(rig: BenchRig) -> None:
    """RESET, SETUP at once (as a console does when it sees idle), a second session, STOP."""
    ctrl = rig.controller
    rig.send_hmi(Command.RESET)
    rig.run_until(lambda: ctrl.state is State.IDLE, 0.1, "idle after RESET")
    rig.run_for(0.015)
    rig.send_hmi(Command.SETUP)
    rig.run_until(lambda: ctrl.state is not State.IDLE, 0.1, "SETUP accepted")
    rig.run_until(lambda: ctrl.state in (State.READY, *FAULTED), 30.0, "ready again")
    assert (ctrl.state, ctrl.sm.fault) == (State.READY, FaultCode.NONE), ctrl.errors
    _crawl(rig, 1.0)
    rig.send_hmi(Command.STOP)
    rig.run_until(lambda: ctrl.state in (State.READY, *FAULTED), 5.0, "second session stopped")
    assert (ctrl.state, ctrl.sm.fault) == (State.READY, FaultCode.NONE), ctrl.errors
    assert not ctrl.errors


def test_after_an_estop_in_motion_reset_and_setup_run_a_second_session(rig: BenchRig) -> None:
    ctrl = rig.controller
    watch = OffWhileFaulted(rig)
    _ready(rig)
    _crawl(rig, 2.0)
    rig.set_estop(True)
    rig.run_until(lambda: ctrl.state is State.ESTOP_LATCHED, 0.05, "e-stop latched")
    rig.run_for(0.5)
    rig.set_estop(False)
    rig.run_for(0.2)
    # the drives report FAULT (safe torque off) until their fault reset after RESET
    assert any(d.state == DriveState.FAULT for d in ctrl.drives.values())
    _reset_setup_and_run_again(rig)
    assert watch.seen > 100 and not watch.bad, watch.bad[:3]


@pytest.mark.parametrize("axis", ["left.handle_x", "right.handle_z"])
def test_after_a_drive_fault_in_motion_reset_and_setup_run_a_second_session(
    rig: BenchRig, axis: str
) -> None:
    ctrl = rig.controller
    watch = OffWhileFaulted(rig)
    _ready(rig)
    _crawl(rig, 2.0)
    rig.fault_drive(axis)
    rig.run_until(lambda: ctrl.state is State.FAULT, 0.05, "drive fault")
    assert ctrl.sm.fault is FaultCode.DRIVE_FAULT
    rig.run_for(0.5)
    _reset_setup_and_run_again(rig)
    assert watch.seen > 100 and not watch.bad, watch.bad[:3]


def test_no_fault_reset_goes_out_when_the_estop_latches_again_right_after_reset(
    rig: BenchRig,
) -> None:
    """RESET starts the nodes' fault reset; an e-stop a few cycles later must cut it off at
    once: FaultReset is a command to power up again, never sent in fault or e-stop."""
    ctrl = rig.controller
    watch = OffWhileFaulted(rig)
    _ready(rig)
    _crawl(rig, 1.0)
    rig.fault_drive("left.handle_x")
    rig.run_until(lambda: ctrl.state is State.FAULT, 0.05, "drive fault")
    rig.run_for(0.2)
    rig.send_hmi(Command.RESET)
    rig.run_until(lambda: ctrl.state is State.IDLE, 0.1, "idle after RESET")
    rig.set_estop(True)
    rig.run_until(lambda: ctrl.state is State.ESTOP_LATCHED, 0.05, "e-stop latched")
    rig.run_for(0.2)
    assert watch.seen > 50
    assert not watch.bad, f"commands other than off in fault or e-stop: {watch.bad[:3]}"


def test_a_safety_stop_during_the_setup_approach_keeps_its_bounds_and_stops_in_time(
    rig: BenchRig,
) -> None:
    """REQ-MOT-009 bounds the stop of an approach (0.2 m/s^2, 1 rad/s^2 on the grip), and
    REQ-SAFE-010 wants the handles still within 0.7 s of the stop: from the approach's top
    speed a quintic within the bound takes 0.94 s, the controller's ramp 0.55 s."""
    ctrl = rig.controller
    rig.run_until(lambda: ctrl.state is State.IDLE, 2.0, "boot")
    rig.send_hmi(Command.SETUP)
    rig.run_until(lambda: ctrl.state is State.SETUP, 0.1, "setup")
    approach_s = ctrl.motion_end - rig.now_s
    assert approach_s > 2.0, "a long approach, so the stop comes in the middle of it"
    rig.run_for(approach_s / 2)
    fastest = max(abs(d.velocity) for d in ctrl.drives.values())
    assert fastest > 0.05, "the handles move near the approach's top speed when the stop comes"
    rig.inject_bus_fault(FaultSpec("drop", "HMI_Heartbeat", rig.now_s, math.inf))
    rig.run_until(lambda: ctrl.state is State.STOPPING, 0.5, "safety stop")
    stop_t, motion = rig.now_s, ctrl.motion
    assert motion is not None
    assert ctrl.motion_end - stop_t <= 0.56, "at rest within 0.56 s (0.05 s + 0.102 / 0.2)"
    ts = np.arange(stop_t - 0.01, ctrl.motion_end + 0.01, 0.001)
    vel = np.array([motion(float(t))[1] for t in ts])
    accel = np.abs(np.diff(vel, axis=0)) / 0.001
    bound = np.array([0.2, 0.2, 1.0] * 2)
    worst = float(np.max(accel / bound))
    assert worst <= 1.0 + 1e-6, f"{worst:.1%} of the approach's deceleration bound"
    assert worst > 0.9, "the bound is what sets the stop's length"
    rig.run_until(lambda: ctrl.state is State.FAULT, 0.7, "still, then fault")
    assert ctrl.sm.fault is FaultCode.HMI_HEARTBEAT
    truth = rig.truth()
    for side in ("left", "right"):
        v = truth.joint_velocities
        speed = math.hypot(v[f"{side}_handle_x"], v[f"{side}_handle_z"])
        assert speed < 2e-3, f"{side} handle still after the stop"
    print(f"\nsafety stop during the approach: still {rig.now_s - stop_t:.3f} s after it began")

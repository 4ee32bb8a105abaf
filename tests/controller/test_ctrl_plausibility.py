"""REQ-SAFE-013: a passive crawl stops when the handle force does not fit the entered chain."""

from __future__ import annotations

from collections.abc import Iterator

import pytest

from bench.canbus import CanPort, open_bus
from bench.controller.reference import ReferenceController
from bench.controller.states import FaultCode, Mode, State
from bench.kinematics.session import CrawlPlan
from bench.rig import unique_virtual_channel

PERIOD_S = 0.005


@pytest.fixture
def ctrl() -> Iterator[ReferenceController]:
    c = ReferenceController(CanPort(open_bus(unique_virtual_channel("plausible"))))
    c.plan = CrawlPlan(c.device.arm, c.device.trajectory)
    c.plan_t0 = 0.0
    c.sm.state, c.sm.mode = State.RUNNING, Mode.PASSIVE_SYNC
    yield c
    c.port.close()


def _crawl(c: ReferenceController, forces: list[tuple[float, float]], t0: float = 0.0) -> float:
    """One control cycle per left-handle force (the right stays at 10 N down); the end time."""
    t = t0
    for f in forces:
        c.force["left"], c.force["right"] = f, (0.0, -10.0)
        c._force_plausibility(t)
        t += PERIOD_S
    return t


def test_a_relaxed_arm_whose_force_drifts_less_than_25_n_runs_on(ctrl: ReferenceController) -> None:
    drift = [(0.0, -10.0 - 20.0 * k / 400) for k in range(400)]  # 20 N over 2 s
    _crawl(ctrl, drift)
    assert ctrl.sm.state is State.RUNNING and not ctrl.errors


def test_a_force_30_n_off_its_start_for_0_2_s_stops_the_crawl_in_force_cap(
    ctrl: ReferenceController,
) -> None:
    t = _crawl(ctrl, [(0.0, -10.0)] * 10)
    _crawl(ctrl, [(30.0, -10.0)] * 41, t)  # 0.2 s: the 41st cycle is 0.2 s after the first
    # a controlled stop along the path, then fault force_cap
    assert (ctrl.sm.state, ctrl.sm._pending_fault) == (State.STOPPING, FaultCode.FORCE_CAP)
    assert "handle force 30.0 N off its value at the crawl's start for 0.20 s" in ctrl.errors[-1]
    assert "the arm does not fit the entered chain" in ctrl.errors[-1]


def test_a_brief_push_does_not_stop_the_crawl(ctrl: ReferenceController) -> None:
    t = _crawl(ctrl, [(0.0, -10.0)] * 10)
    t = _crawl(ctrl, [(30.0, -10.0)] * 30, t)  # 0.15 s
    _crawl(ctrl, [(0.0, -10.0)] * 100, t)
    assert ctrl.sm.state is State.RUNNING and not ctrl.errors


@pytest.mark.parametrize("mode", [Mode.ACTIVE, Mode.LATERAL_BEND])
def test_a_session_the_patient_drives_or_that_holds_the_handles_is_not_judged(
    ctrl: ReferenceController, mode: Mode
) -> None:
    ctrl.sm.mode = mode
    t = _crawl(ctrl, [(0.0, -10.0)] * 10)
    _crawl(ctrl, [(60.0, -10.0)] * 100, t)
    assert ctrl.sm.state is State.RUNNING and not ctrl.errors


def test_the_approach_before_the_crawl_is_not_judged(ctrl: ReferenceController) -> None:
    ctrl.plan_t0 = 10.0  # the handles still move to the start pose
    _crawl(ctrl, [(0.0, -10.0)] * 10 + [(60.0, -10.0)] * 100)
    assert ctrl.sm.state is State.RUNNING and not ctrl.errors

"""The controller's own check of every setpoint: travel, speed and acceleration limits."""

from __future__ import annotations

import numpy as np
import pytest

from bench.canbus import CanPort, open_bus
from bench.controller.reference import ReferenceController
from bench.controller.states import FaultCode, State
from bench.rig import unique_virtual_channel


@pytest.fixture
def ctrl() -> ReferenceController:
    c = ReferenceController(CanPort(open_bus(unique_virtual_channel("safety"))))
    c.sm.state = State.SETUP  # moving, so a violation is a fault
    yield c
    c.port.close()


def _pose(c: ReferenceController) -> np.ndarray:
    h = c.device.machine.handle
    one = [h.travel_x_m.centre, h.travel_z_m.centre, h.phi_rad.centre]
    return np.array(one * 2)


def test_a_setpoint_inside_everything_passes(ctrl: ReferenceController) -> None:
    assert ctrl._safe(_pose(ctrl), np.zeros(6), 1.0)
    assert ctrl.sm.state is State.SETUP


def test_a_setpoint_outside_the_travel_faults_range(ctrl: ReferenceController) -> None:
    pos = _pose(ctrl)
    pos[3] = 1.7  # right handle x beyond its 1.60 m travel
    assert not ctrl._safe(pos, np.zeros(6), 1.0)
    assert (ctrl.sm.state, ctrl.sm.fault) == (State.FAULT, FaultCode.RANGE)
    assert "right handle setpoint outside the machine travel" in ctrl.errors[-1]


def test_a_setpoint_faster_than_its_drive_faults(ctrl: ReferenceController) -> None:
    vel = np.zeros(6)
    vel[1] = 0.6  # left handle z: the drive does 0.5 m/s
    assert not ctrl._safe(_pose(ctrl), vel, 1.0)
    assert ctrl.sm.fault is FaultCode.RANGE
    assert "left.handle_z setpoint speed 0.6 above 0.5" in ctrl.errors[-1]


def test_a_setpoint_jump_in_speed_faults(ctrl: ReferenceController) -> None:
    vel = np.zeros(6)
    vel[2] = 0.5  # 0.5 rad/s within one 5 ms cycle: 100 rad/s^2
    assert not ctrl._safe(_pose(ctrl), vel, 1.0)
    assert "left.handle_phi setpoint acceleration 100 above 30" in ctrl.errors[-1]


def test_non_finite_setpoints_fault(ctrl: ReferenceController) -> None:
    pos = _pose(ctrl)
    pos[0] = np.nan
    assert not ctrl._safe(pos, np.zeros(6), 1.0)
    assert ctrl.errors[-1] == "non-finite setpoint"

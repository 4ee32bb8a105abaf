"""The other emulated nodes: tail stepper, setup actuators, force sensors, safety; heartbeats
and the protocol version check."""

from __future__ import annotations

from collections.abc import Iterator

import pytest
from nodeharness import Bench

from bench.canbus import default_codec
from bench.nodes import DriveNode, SafetyNode, StepperNode
from bench.nodes.safety import limit_switch_bits
from bench.plant.api import ALL_AXES, ForceReading
from bench.protocol import DriveCommand as C
from bench.protocol import DriveState, NodeFault, SafetyState, SetupState, StepperState


@pytest.fixture
def bench(vspec: str) -> Iterator[Bench]:
    b = Bench(vspec)
    yield b
    b.close()


def test_stepper_ramps_to_target_at_the_speed_limit(bench: Bench) -> None:
    bench.every("TailStepper_Command", {"Command": 1, "TargetAngle": 0.1, "MaxVelocity": 0.2})
    bench.run(0.25)
    node = bench.host.node("tail.bend")
    assert isinstance(node, StepperNode) and node.state == StepperState.MOVING
    pos = bench.plant.read("tail.bend").position
    assert 0.02 < pos < 0.05  # 0.2 rad/s for ~0.24 s, lagging the first-order plant
    assert bench.status("TailStepper_Status")["State"] == StepperState.MOVING
    bench.run(0.6)
    st = bench.status("TailStepper_Status")
    assert st["State"] == StepperState.HOLDING
    assert st["Position"] == pytest.approx(0.1, abs=2e-4)
    assert st["AtTarget"] == 1
    assert st["StepCount"] == round(0.1 * 1e5)
    bench.every("TailStepper_Command", {"Command": 0, "TargetAngle": 0.1})
    bench.run(0.02)
    assert node.state == StepperState.DISABLED and not bench.plant.axes["tail.bend"].enabled


def test_stepper_faults_on_timeout_and_resets(bench: Bench) -> None:
    bench.every("TailStepper_Command", {"Command": 1, "TargetAngle": 0.0})
    bench.run(0.05)
    bench.stop("TailStepper_Command")
    bench.run(0.1)
    assert bench.status("TailStepper_Status")["FaultCode"] == NodeFault.COMM_TIMEOUT
    assert bench.status("TailStepper_Status")["State"] == StepperState.FAULT
    bench.every("TailStepper_Command", {"Command": 3, "TargetAngle": 0.0})
    bench.run(0.03)
    assert bench.status("TailStepper_Status")["State"] == StepperState.DISABLED


def test_setup_axes_move_to_their_targets(bench: Bench) -> None:
    targets = {"BedLift": 0.6, "SupportHeight": 0.22, "SupportForeAft": 0.95}
    bench.every("Setup_Command", {"Command": 1, **targets})
    bench.step(2)
    node = bench.host.node("setup")
    assert node.state == SetupState.MOVING  # type: ignore[attr-defined]
    bench.run(0.5)
    st = bench.status("Setup_Status")
    assert st["State"] == SetupState.IN_POSITION
    for k, v in targets.items():
        assert st[k] == pytest.approx(v, abs=2e-4)
    bench.every("Setup_Command", {"Command": 0, **targets})
    bench.run(0.1)
    assert bench.status("Setup_Status")["State"] in (SetupState.IDLE, SetupState.IN_POSITION)


def test_force_sensors_report_and_flag_over_range(bench: Bench) -> None:
    bench.plant.forces["left"] = ForceReading(12.3, -4.5, 0.67)
    bench.plant.forces["right"] = ForceReading(1500.0, 0.0, 0.0)
    bench.run(0.03)
    left = bench.status("LeftHandleForce")
    assert (left["Fx"], left["Fz"], left["Torque"]) == pytest.approx((12.3, -4.5, 0.67), abs=0.06)
    assert left["Status"] == 0
    right = bench.status("RightHandleForce")
    assert right["Status"] == 1 and right["Fx"] == pytest.approx(1000.0)  # saturated, flagged


def test_safety_node_latches_the_estop_until_release_and_reset(bench: Bench) -> None:
    bench.run(0.02)
    assert bench.status("Safety_Status")["SafetyState"] == SafetyState.NORMAL
    bench.plant.set_estop(True)
    bench.run(0.02)
    st = bench.status("Safety_Status")
    assert st["SafetyState"] == SafetyState.ESTOP
    assert (st["EStopPressed"], st["EStopLatched"], st["StoActive"], st["Reason"]) == (1, 1, 1, 1)
    bench.every("Hmi_SessionCommand", {"Command": 4})  # reset while pressed: refused
    bench.run(0.12)
    bench.every("Hmi_SessionCommand", {"Command": 0})
    bench.plant.set_estop(False)
    bench.run(0.12)
    assert bench.status("Safety_Status")["SafetyState"] == SafetyState.RESET_REQUIRED
    bench.every("Hmi_SessionCommand", {"Command": 4})
    bench.run(0.12)
    st = bench.status("Safety_Status")
    assert st["SafetyState"] == SafetyState.NORMAL and st["StoActive"] == 0
    node = bench.host.node("safety")
    assert isinstance(node, SafetyNode) and not node.latched


def test_limit_switches_are_reported_as_a_bitmask(bench: Bench) -> None:
    bench.plant.axes["left.handle_z"].position = 1.0  # at the max end
    bench.run(0.02)
    bits = int(bench.status("Safety_Status")["LimitSwitches"])
    k = ALL_AXES.index("left.handle_z")
    assert bits == 1 << (2 * k + 1)
    assert limit_switch_bits({"left.handle_x.min": True}) == 1


def test_every_node_sends_its_heartbeat_with_the_protocol_version(bench: Bench) -> None:
    bench.run(0.25)
    major, minor, _ = default_codec().protocol_version
    hbs = [m for m in bench.seen if m.endswith("_Heartbeat")]
    assert len(hbs) == 11  # 6 drives, stepper, setup, 2 force sensors, safety
    for name in hbs:
        hb = bench.last[name]
        assert bench.seen[name] == 3  # at 0.001, 0.1, 0.2 s
        assert (hb["NodeState"], hb["ProtocolMajor"], hb["ProtocolMinor"]) == (5, major, minor)


def test_a_controller_with_another_major_version_cannot_enable_drives(bench: Bench) -> None:
    bench.every("ProtocolVersion", {"Major": 2, "Minor": 0, "Patch": 0})
    bench.drive(C.SHUTDOWN)
    bench.run(0.02)
    node = bench.host.node("left.handle_x")
    assert isinstance(node, DriveNode)
    assert bench.host.protocol_mismatch
    assert node.state == DriveState.SWITCH_ON_DISABLED  # Shutdown refused
    bench.every("ProtocolVersion", {"Major": 1, "Minor": 0, "Patch": 0})
    bench.run(1.01)
    assert not bench.host.protocol_mismatch
    assert node.state == DriveState.READY_TO_SWITCH_ON


def test_protocol_mismatch_while_enabled_faults_the_drive(bench: Bench) -> None:
    bench.drive(C.SHUTDOWN)
    bench.run(0.02)
    bench.drive(C.ENABLE_OPERATION)
    bench.run(0.02)
    bench.every("ProtocolVersion", {"Major": 3})
    bench.run(0.01)
    node = bench.host.node("left.handle_x")
    assert node.fault_code == NodeFault.PROTOCOL_MISMATCH

"""The emulated servo drive: CiA 402 states, setpoints into the plant, rejected frames, faults."""

from __future__ import annotations

from collections.abc import Iterator

import pytest
from nodeharness import Bench

from bench.canbus import FaultSpec
from bench.nodes import DriveNode, NodeConfig
from bench.plant.api import DriveFault
from bench.protocol import DriveCommand as C
from bench.protocol import DriveState as S
from bench.protocol import NodeFault

AXIS = "left.handle_x"


@pytest.fixture
def bench(vspec: str) -> Iterator[Bench]:
    b = Bench(vspec)
    yield b
    b.close()


def _drive(b: Bench) -> DriveNode:
    node = b.host.node(AXIS)
    assert isinstance(node, DriveNode)
    return node


def _enable(b: Bench, position: float = 1.25) -> None:
    b.drive(C.SHUTDOWN, position)
    b.run(0.02)
    b.drive(C.ENABLE_OPERATION, position)
    b.run(0.05)
    assert _drive(b).state == S.OPERATION_ENABLED


def test_boots_into_switch_on_disabled_and_reports_it(bench: Bench) -> None:
    bench.run(0.01)
    assert bench.status()["State"] == S.SWITCH_ON_DISABLED
    assert bench.status()["FaultCode"] == NodeFault.NONE
    assert _drive(bench).transitions[0][1:] == (S.NOT_READY_TO_SWITCH_ON, S.SWITCH_ON_DISABLED)


def test_full_cia402_sequence_and_the_plant_follows(bench: Bench) -> None:
    d = _drive(bench)
    bench.drive(C.ENABLE_OPERATION)  # not allowed from SwitchOnDisabled
    bench.run(0.02)
    assert d.state == S.SWITCH_ON_DISABLED
    for cmd, state in [
        (C.SHUTDOWN, S.READY_TO_SWITCH_ON),
        (C.SWITCH_ON, S.SWITCHED_ON),
        (C.ENABLE_OPERATION, S.OPERATION_ENABLED),
    ]:
        bench.drive(cmd, 1.40)
        bench.run(0.02)
        assert d.state == state, cmd
    bench.run(0.2)
    assert bench.plant.read(AXIS).position == pytest.approx(1.40, abs=1e-4)
    assert bench.status()["Position"] == pytest.approx(1.40, abs=2e-5)
    assert bench.status()["State"] == S.OPERATION_ENABLED
    bench.drive(C.DISABLE_OPERATION, 1.0)
    bench.run(0.1)
    assert d.state == S.SWITCHED_ON
    assert bench.plant.read(AXIS).position == pytest.approx(1.40, abs=1e-4)  # power off: no move
    bench.drive(C.SHUTDOWN)
    bench.run(0.01)
    assert d.state == S.READY_TO_SWITCH_ON
    bench.drive(C.DISABLE_VOLTAGE)
    bench.run(0.01)
    assert d.state == S.SWITCH_ON_DISABLED


def test_enable_operation_from_ready_to_switch_on_goes_straight_through(bench: Bench) -> None:
    _enable(bench)
    states = [new for _, _, new in _drive(bench).transitions]
    assert states[-3:] == [S.READY_TO_SWITCH_ON, S.SWITCHED_ON, S.OPERATION_ENABLED]


def test_quick_stop_holds_position_and_enable_resumes(bench: Bench) -> None:
    _enable(bench, 1.25)
    bench.drive(C.ENABLE_OPERATION, 1.5)
    bench.run(0.006)
    bench.drive(C.QUICK_STOP, 1.5)
    bench.run(0.01)
    d = _drive(bench)
    assert d.state == S.QUICK_STOP_ACTIVE
    held = d.hold_position
    assert held is not None and 1.25 < held < 1.5
    bench.run(0.2)
    assert bench.plant.read(AXIS).position == pytest.approx(held, abs=5e-3)
    bench.drive(C.ENABLE_OPERATION, 1.5)
    bench.run(0.3)
    assert d.state == S.OPERATION_ENABLED
    assert bench.plant.read(AXIS).position == pytest.approx(1.5, abs=1e-4)


@pytest.mark.parametrize(
    ("kind", "code"),
    [
        ("bad_crc", NodeFault.CRC_ERRORS),
        ("corrupt", NodeFault.CRC_ERRORS),
        ("freeze_counter", NodeFault.COUNTER_ERRORS),
    ],
)
def test_drive_faults_after_three_bad_setpoints_in_a_row(
    vspec: str, kind: str, code: NodeFault
) -> None:
    b = Bench(vspec)
    try:
        _enable(b)
        b.ctrl.injector.add(  # type: ignore[union-attr]
            FaultSpec(kind, "LeftHandleX_Setpoint", start_s=b.clock.now_s)
        )
        b.run(0.03)
        d = _drive(b)
        assert d.state == S.FAULT
        assert d.fault_code == code
        assert b.status()["State"] == S.FAULT and b.status()["FaultCode"] == code
        assert sum(d.rejects.values()) >= 3
        assert b.host.port.stats.rejected_total >= 3
    finally:
        b.close()


def test_skipped_counters_in_a_row_fault_the_drive(vspec: str) -> None:
    b = Bench(vspec)
    try:
        _enable(b)
        b.ctrl.injector.add(  # type: ignore[union-attr]
            FaultSpec("drop", "LeftHandleX_Setpoint", start_s=b.clock.now_s, every=2)
        )
        b.run(0.04)
        d = _drive(b)
        assert d.rejects["counter_skipped"] >= 3  # every frame that arrives follows a gap
        assert d.state == S.FAULT and d.fault_code == NodeFault.COUNTER_ERRORS
    finally:
        b.close()


def test_duplicates_are_rejected_but_never_three_in_a_row(vspec: str) -> None:
    b = Bench(vspec)
    try:
        _enable(b)
        b.ctrl.injector.add(  # type: ignore[union-attr]
            FaultSpec("duplicate", "LeftHandleX_Setpoint", start_s=b.clock.now_s)
        )
        b.run(0.1)
        d = _drive(b)
        assert d.state == S.OPERATION_ENABLED
        assert d.rejects["counter_repeated"] == 20
    finally:
        b.close()


def test_isolated_bad_frames_are_rejected_but_tolerated(vspec: str) -> None:
    b = Bench(vspec)
    try:
        _enable(b)
        t = b.clock.now_s
        b.ctrl.injector.add(  # type: ignore[union-attr]
            FaultSpec("bad_crc", "LeftHandleX_Setpoint", start_s=t, end_s=t + 0.1, every=2)
        )
        b.run(0.15)
        d = _drive(b)
        assert d.state == S.OPERATION_ENABLED
        assert d.rejects["crc"] == 10
        assert b.host.port.stats.rejected["crc"] == 10
    finally:
        b.close()


def test_the_number_in_a_row_is_configurable(vspec: str) -> None:
    b = Bench(vspec, config=NodeConfig(max_rejects_in_row=6))
    try:
        _enable(b)
        t = b.clock.now_s
        b.ctrl.injector.add(  # type: ignore[union-attr]
            FaultSpec("bad_crc", "LeftHandleX_Setpoint", start_s=t, end_s=t + 0.025)
        )
        b.run(0.05)  # 5 bad frames in a row: not yet
        assert _drive(b).state == S.OPERATION_ENABLED
        t = b.clock.now_s
        b.ctrl.injector.add(  # type: ignore[union-attr]
            FaultSpec("bad_crc", "LeftHandleX_Setpoint", start_s=t, end_s=t + 0.03)
        )
        b.run(0.05)
        assert _drive(b).state == S.FAULT
    finally:
        b.close()


def test_out_of_range_setpoints_fault_the_drive(bench: Bench) -> None:
    _enable(bench)
    spec = bench.codec.spec("LeftHandleX_Setpoint")
    from bench.canbus import e2e_crc
    from bench.canbus.faults import _set_bits

    d = _drive(bench)
    bench.stop("LeftHandleX_Setpoint")
    for _ in range(3):  # a raw Position beyond the DBC's 2.0 m, with a valid CRC and counter
        bench.step(5)
        counter = bench.ctrl.e2e.next_tx(spec.name)
        data = bytearray(bench.codec.encode(spec.name, {"Command": 3, "Position": 1.25}, counter))
        _set_bits(data, 16, 20, 300000)  # 3.0 m
        data[0] = e2e_crc(spec.frame_id, data, 0)
        import can

        bench.ctrl.bus.send(
            can.Message(
                arbitration_id=spec.frame_id,
                data=bytes(data),
                is_extended_id=False,
                timestamp=bench.clock.now_s,
            )
        )
    bench.step(2)
    assert d.rejects["range"] == 3
    assert d.state == S.FAULT and d.fault_code == NodeFault.RANGE_ERRORS


def test_setpoint_timeout_faults_the_drive(bench: Bench) -> None:
    _enable(bench)
    bench.stop("LeftHandleX_Setpoint")
    bench.run(0.04)
    assert _drive(bench).state == S.OPERATION_ENABLED
    bench.run(0.03)
    assert _drive(bench).state == S.FAULT
    assert _drive(bench).fault_code == NodeFault.COMM_TIMEOUT
    assert not bench.plant.axes[AXIS].enabled


def test_plant_fault_and_fault_reset_on_the_rising_edge(bench: Bench) -> None:
    _enable(bench)
    bench.plant.inject_fault(AXIS, DriveFault.FOLLOWING_ERROR)
    bench.run(0.01)
    d = _drive(bench)
    assert d.state == S.FAULT and d.fault_code == NodeFault.FOLLOWING_ERROR
    assert bench.status()["FaultCode"] == NodeFault.FOLLOWING_ERROR
    assert S.FAULT_REACTION_ACTIVE in [new for _, _, new in d.transitions]
    bench.drive(C.FAULT_RESET)
    bench.run(0.02)
    assert d.state == S.SWITCH_ON_DISABLED and d.fault_code == NodeFault.NONE
    bench.drive(C.SHUTDOWN)
    bench.run(0.02)
    assert d.state == S.READY_TO_SWITCH_ON


def test_holding_fault_reset_does_not_clear_a_new_fault(bench: Bench) -> None:
    _enable(bench)
    bench.plant.inject_fault(AXIS, DriveFault.OVERLOAD)
    bench.run(0.01)
    bench.drive(C.FAULT_RESET)
    bench.run(0.02)
    d = _drive(bench)
    assert d.state == S.SWITCH_ON_DISABLED
    bench.plant.inject_fault(AXIS, DriveFault.OVERLOAD)
    bench.run(0.02)  # FaultReset still held: no new edge
    assert d.state == S.FAULT
    bench.drive(C.SHUTDOWN)
    bench.run(0.01)
    bench.drive(C.FAULT_RESET)
    bench.run(0.01)
    assert d.state == S.SWITCH_ON_DISABLED


def test_an_injected_fault_with_a_duration_refuses_fault_reset_until_it_ends(
    bench: Bench,
) -> None:
    """A scenario's ``drive_fault`` with ``for_s``: a broken drive, not a tripped one."""
    _enable(bench)
    d = _drive(bench)
    d.inject_fault(NodeFault.INTERNAL, bench.clock.now_s, for_s=0.1)
    bench.run(0.01)
    assert d.state == S.FAULT
    for _ in range(4):  # rising edges of FaultReset inside the 0.1 s: the fault stays
        bench.drive(C.FAULT_RESET)
        bench.run(0.01)
        bench.drive(C.DISABLE_VOLTAGE)
        bench.run(0.01)
    assert d.state == S.FAULT and d.fault_code == NodeFault.INTERNAL
    bench.run(0.06)
    bench.drive(C.FAULT_RESET)  # the first edge after it clears it
    bench.run(0.01)
    assert d.state == S.SWITCH_ON_DISABLED and d.fault_code == NodeFault.NONE


def test_estop_faults_enabled_drives_until_released_and_reset(bench: Bench) -> None:
    _enable(bench)
    bench.plant.set_estop(True)
    bench.run(0.03)
    d = _drive(bench)
    assert d.state == S.FAULT and d.fault_code == NodeFault.ESTOP
    assert bench.status("Safety_Status")["StoActive"] == 1
    bench.drive(C.FAULT_RESET)
    bench.run(0.02)
    assert d.state == S.FAULT  # STO still active
    bench.plant.set_estop(False)
    bench.drive(C.SHUTDOWN)
    bench.run(0.02)
    bench.drive(C.FAULT_RESET)
    bench.run(0.02)
    assert d.state == S.FAULT  # released, but the safety latch needs the HMI reset
    bench.every("Hmi_SessionCommand", {"Command": 4})
    bench.drive(C.SHUTDOWN)
    bench.run(0.12)
    bench.drive(C.FAULT_RESET)
    bench.run(0.02)
    assert d.state == S.SWITCH_ON_DISABLED
    _enable(bench)


def test_status_and_heartbeat_go_out_at_their_cycle_times(bench: Bench) -> None:
    bench.run(1.0)
    assert bench.seen["LeftHandleX_Status"] == 201  # 5 ms, from the first step
    assert bench.seen["LeftHandleX_Heartbeat"] == 11  # 100 ms
    hb = bench.last["LeftHandleX_Heartbeat"]
    assert hb["NodeState"] == 5 and hb["ProtocolMajor"] == 1 and hb["ProtocolMinor"] == 0
    times = [f.time_s for f in bench.frames if f.name == "LeftHandleX_Status"]
    gaps = {round(b - a, 6) for a, b in zip(times[1:], times[2:], strict=False)}
    assert gaps == {0.005}


def test_the_drive_commands_its_plant_once_per_setpoint_not_every_step(bench: Bench) -> None:
    """Interpolated position mode: each setpoint is handed over once and extrapolated with its
    feed-forward until the next (re-commanding every step would restart that every step)."""
    _enable(bench, 1.25)
    before = bench.plant.commands
    bench.run(0.1)  # LeftHandleX_Setpoint every 5 ms, the node steps every 1 ms
    assert bench.plant.commands - before == 20
    bench.drive(C.QUICK_STOP, 1.25)
    bench.run(0.01)
    assert _drive(bench).state == S.QUICK_STOP_ACTIVE
    before = bench.plant.commands
    bench.run(0.05)
    assert bench.plant.commands == before  # the hold was commanded once, on entering
    bench.drive(C.ENABLE_OPERATION, 1.3)
    bench.run(0.05)
    assert _drive(bench).state == S.OPERATION_ENABLED
    assert bench.plant.commands - before in (10, 11)  # commanding resumes with the setpoints
    assert bench.plant.read(AXIS).position == pytest.approx(1.3, abs=0.05)


def test_a_plant_without_fault_is_checked_through_its_readings(bench: Bench) -> None:
    """An older Plant with no ``fault()``: the drive sees a plant fault in the reading."""

    class OlderPlant:
        def __init__(self, plant: object) -> None:
            self._plant = plant

        def __getattr__(self, name: str) -> object:
            if name == "fault":
                raise AttributeError(name)
            return getattr(self._plant, name)

    _enable(bench, 1.25)
    fake = bench.plant
    _drive(bench).plant = OlderPlant(fake)  # type: ignore[assignment]
    bench.run(0.02)
    assert _drive(bench).state == S.OPERATION_ENABLED
    fake.inject_fault(AXIS, DriveFault.OVERLOAD)
    bench.run(0.01)
    assert _drive(bench).state == S.FAULT and _drive(bench).fault_code == NodeFault.OVERLOAD

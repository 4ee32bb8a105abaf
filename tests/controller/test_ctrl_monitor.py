"""The controller's monitoring as pure functions: same inputs, same result, inputs untouched."""

from __future__ import annotations

import dataclasses

from bench.controller.config import ControllerConfig
from bench.controller.inputs import WATCHED, DriveIn
from bench.controller.monitor import (
    Plausibility,
    Seen,
    monitor,
    passive_crawl,
    plausibility,
)
from bench.controller.states import FaultCode, Mode, SessionStateMachine, State
from bench.device.axes import SERVO_AXES
from bench.protocol import DriveState

CFG = ControllerConfig()
_ENABLED = int(DriveState.OPERATION_ENABLED)
_FAULT = int(DriveState.FAULT)


def _sm(state: State, mode: Mode = Mode.NONE) -> SessionStateMachine:
    sm = SessionStateMachine()
    sm.state, sm.mode = state, mode
    return sm


def _drives(
    state: dict[str, int] | None = None, status_t: dict[str, float] | None = None, fault: int = 0
) -> dict[str, DriveIn]:
    """Every drive enabled with a status a cycle before t = 10 s, but where given."""
    state, status_t = state or {}, status_t or {}
    return {
        a: DriveIn(state=state.get(a, _ENABLED), fault=fault, status_t=status_t.get(a, 9.995))
        for a in SERVO_AXES
    }


def _seen(now: float = 10.0, **changes: object) -> Seen:
    """Everything heard a cycle ago, drives enabled, no force, no e-stop."""
    base = Seen(
        now=now,
        up_s=now,
        estop=False,
        booted=True,
        heartbeat_t={n: now - 0.005 for n in WATCHED},
        hmi_t=now - 0.005,
        drives=_drives(),
        setup_waiting=False,
        force_N=20.0,
        over_cap=False,
    )
    return dataclasses.replace(base, **changes)  # type: ignore[arg-type]


def test_nothing_found_leaves_the_state_and_keeps_the_force() -> None:
    sm = _sm(State.RUNNING, Mode.PASSIVE_SYNC)
    out = monitor(sm, _seen(), CFG)
    assert out.found == () and out.sm.state is State.RUNNING and out.force_N == 20.0
    assert out.sm is not sm


def test_the_input_state_machine_is_not_changed() -> None:
    sm = _sm(State.RUNNING, Mode.PASSIVE_SYNC)
    out = monitor(sm, _seen(hmi_t=9.0), CFG)
    assert (out.sm.state, out.sm._pending_fault) == (State.STOPPING, FaultCode.HMI_HEARTBEAT)
    assert sm.state is State.RUNNING and sm._pending_fault is FaultCode.NONE


def test_each_deadline_is_the_configs_not_one_cycle_more() -> None:
    sm = _sm(State.RUNNING, Mode.PASSIVE_SYNC)
    ok = monitor(sm, _seen(hmi_t=10.0 - CFG.hmi_timeout_s + 0.001), CFG)
    late = monitor(sm, _seen(hmi_t=10.0 - CFG.hmi_timeout_s - 0.005), CFG)
    assert ok.found == () and [f.what for f in late.found] == ["HMI heartbeat"]
    node = dict.fromkeys(WATCHED, 10.0) | {"right.force": 10.0 - CFG.node_timeout_s - 0.005}
    out = monitor(sm, _seen(heartbeat_t=node), CFG)
    assert [f.what for f in out.found] == ["right.force heartbeat"]
    assert out.sm._pending_fault is FaultCode.DRIVE_HEARTBEAT
    late_t = 10.0 - CFG.status_timeout_s - 0.005
    out = monitor(sm, _seen(drives=_drives(status_t={"left.handle_phi": late_t})), CFG)
    assert [f.what for f in out.found] == ["left.handle_phi status"]


def test_a_drive_fault_is_immediate_and_an_estop_wins_over_everything() -> None:
    sm = _sm(State.RUNNING, Mode.PASSIVE_ALTERNATING)
    faulted = _drives(state={"right.handle_z": _FAULT}, fault=7)
    out = monitor(sm, _seen(drives=faulted), CFG)
    assert (out.sm.state, out.sm.fault) == (State.FAULT, FaultCode.DRIVE_FAULT)
    assert [(f.kind, f.what, f.value) for f in out.found] == [("drive_fault", "right.handle_z", 7)]
    out = monitor(sm, _seen(estop=True, hmi_t=0.0, force_N=400.0), CFG)
    assert (out.sm.state, out.sm.fault) == (State.ESTOP_LATCHED, FaultCode.ESTOP)
    assert [f.kind for f in out.found] == ["estop"] and out.force_N is None


def test_rules_apply_to_the_state_the_earlier_ones_left() -> None:
    """A heartbeat loss in SETUP starts a stop, which ends SETUP's wait for a drive in FAULT:
    the drive's fault then faults the machine at once, as it would outside the wait."""
    waiting = _seen(drives=_drives(state={"left.handle_x": _FAULT}), setup_waiting=True)
    assert monitor(_sm(State.SETUP), waiting, CFG).sm.state is State.SETUP
    out = monitor(_sm(State.SETUP), dataclasses.replace(waiting, hmi_t=0.0), CFG)
    assert (out.sm.state, out.sm.fault) == (State.FAULT, FaultCode.DRIVE_FAULT)


def test_the_force_cap_is_reported_once_per_excursion_and_only_while_moving() -> None:
    sm = _sm(State.RUNNING, Mode.ACTIVE)
    first = monitor(sm, _seen(force_N=CFG.force_cap_N + 1), CFG)
    assert [f.kind for f in first.found] == ["force_cap"] and first.over_cap
    again = monitor(first.sm, _seen(force_N=CFG.force_cap_N + 1, over_cap=True), CFG)
    assert again.found == () and again.over_cap
    ready = monitor(_sm(State.READY), _seen(force_N=CFG.force_cap_N + 50), CFG)
    assert ready.found == () and ready.sm.state is State.READY and not ready.over_cap


def test_boot_ends_when_every_node_was_heard_and_a_slow_one_is_named() -> None:
    out = monitor(_sm(State.BOOT), _seen(), CFG)
    assert out.sm.state is State.IDLE
    silent = {n: 1.0 for n in WATCHED if n != "safety"}
    out = monitor(_sm(State.BOOT), _seen(up_s=CFG.boot_timeout_s + 1, heartbeat_t=silent), CFG)
    assert out.sm.state is State.BOOT and [(f.kind, f.what) for f in out.found] == [
        ("boot_slow", "safety")
    ]


def test_plausibility_tares_then_stops_after_its_time_and_not_before() -> None:
    assert passive_crawl(State.RUNNING, Mode.PASSIVE_SYNC, True, True)
    assert not passive_crawl(State.RUNNING, Mode.ACTIVE, True, True)
    assert not passive_crawl(State.RUNNING, Mode.PASSIVE_SYNC, True, False)
    mem = plausibility(Plausibility(), True, (1.0, -20.0, 1.0, -20.0), 0.0, CFG)
    assert mem.tare == (1.0, -20.0, 1.0, -20.0) and not mem.problem
    off = (1.0, -20.0, 1.0, -20.0 - CFG.plausible_force_N - 1)  # the right side only
    t = 0.005
    while t < CFG.plausible_force_s - 1e-6:
        mem = plausibility(mem, True, off, t, CFG)
        assert not mem.problem, t
        t += 0.005
    mem = plausibility(mem, True, off, 0.005 + CFG.plausible_force_s, CFG)
    assert "the arm does not fit the entered chain" in mem.problem and mem.tare is None
    assert plausibility(mem, False, off, 9.0, CFG) == Plausibility()

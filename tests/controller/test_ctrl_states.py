"""Every transition of the session state machine, and every refusal with its reason."""

from __future__ import annotations

import pytest

from bench.controller.states import (
    Command,
    FaultCode,
    Mode,
    Reject,
    SessionEvent,
    SessionStateMachine,
    State,
)


def _in(state: State) -> SessionStateMachine:
    """A state machine driven the normal way into ``state``."""
    sm = SessionStateMachine()
    path: dict[State, list[object]] = {
        State.BOOT: [],
        State.IDLE: [SessionEvent.BOOT_DONE],
        State.SETUP: [SessionEvent.BOOT_DONE, Command.SETUP],
        State.READY: [SessionEvent.BOOT_DONE, Command.SETUP, SessionEvent.SETUP_DONE],
        State.RUNNING: [
            SessionEvent.BOOT_DONE,
            Command.SETUP,
            SessionEvent.SETUP_DONE,
            Command.START,
        ],
        State.STOPPING: [
            SessionEvent.BOOT_DONE,
            Command.SETUP,
            SessionEvent.SETUP_DONE,
            Command.START,
            Command.STOP,
        ],
        State.FAULT: [SessionEvent.BOOT_DONE, FaultCode.DRIVE_FAULT],
        State.ESTOP_LATCHED: [
            SessionEvent.BOOT_DONE,
            SessionEvent.ESTOP_PRESSED,
            SessionEvent.ESTOP_RELEASED,
        ],
    }
    for step in path[state]:
        if isinstance(step, Command):
            assert sm.command(step, Mode.PASSIVE_SYNC).accepted
        elif isinstance(step, FaultCode):
            sm.fail(step, controlled=False)
        else:
            assert isinstance(step, SessionEvent)
            sm.event(step)
    assert sm.state is state
    return sm


ACCEPTED = [
    (State.IDLE, Command.SETUP, State.SETUP),
    (State.SETUP, Command.STOP, State.IDLE),
    (State.READY, Command.START, State.RUNNING),
    (State.READY, Command.SETUP, State.SETUP),
    (State.RUNNING, Command.STOP, State.STOPPING),
    (State.FAULT, Command.RESET, State.IDLE),
    (State.ESTOP_LATCHED, Command.RESET, State.IDLE),
]


@pytest.mark.parametrize(("start", "cmd", "end"), ACCEPTED)
def test_accepted_commands(start: State, cmd: Command, end: State) -> None:
    sm = _in(start)
    out = sm.command(cmd, Mode.PASSIVE_ALTERNATING)
    assert out.accepted and out.reason is Reject.NONE
    assert sm.state is end


def _expected_refusal(state: State, cmd: Command) -> Reject:
    if cmd is Command.START and state is State.IDLE:
        return Reject.NOT_SET_UP
    if state in (State.FAULT, State.ESTOP_LATCHED):
        return Reject.FAULT_ACTIVE
    return Reject.NOT_IN_THIS_STATE


REFUSED = [
    (s, c)
    for s in State
    for c in (Command.SETUP, Command.START, Command.STOP, Command.RESET)
    if (s, c) not in {(a, b) for a, b, _ in ACCEPTED}
]


@pytest.mark.parametrize(("state", "cmd"), REFUSED)
def test_refused_commands_keep_the_state_and_say_why(state: State, cmd: Command) -> None:
    sm = _in(state)
    out = sm.command(cmd, Mode.PASSIVE_SYNC)
    assert not out.accepted
    assert out.reason is _expected_refusal(state, cmd), out
    assert out.detail, "the HMI gets a readable reason"
    assert sm.state is state


def test_start_without_mode_is_a_bad_parameter() -> None:
    sm = _in(State.READY)
    out = sm.command(Command.START, Mode.NONE)
    assert (out.accepted, out.reason) == (False, Reject.BAD_PARAMETER)
    assert sm.state is State.READY


def test_unknown_command() -> None:
    out = _in(State.READY).command(Command.NONE)
    assert (out.accepted, out.reason) == (False, Reject.UNKNOWN_COMMAND)


def test_boot_and_setup_events() -> None:
    sm = SessionStateMachine()
    sm.event(SessionEvent.SETUP_DONE)  # not in SETUP: ignored
    assert sm.state is State.BOOT
    sm.event(SessionEvent.BOOT_DONE)
    assert sm.state is State.IDLE


def test_session_end_and_stop_ramp_return_to_ready() -> None:
    sm = _in(State.RUNNING)
    assert sm.mode is Mode.PASSIVE_SYNC and sm.moving
    sm.event(SessionEvent.MOTION_DONE)
    assert sm.state is State.STOPPING and sm.moving
    sm.event(SessionEvent.STILL)
    assert (sm.state, sm.fault, sm.mode) == (State.READY, FaultCode.NONE, Mode.NONE)
    assert not sm.moving


@pytest.mark.parametrize("code", [FaultCode.FORCE_CAP, FaultCode.HMI_HEARTBEAT])
def test_controlled_safety_stop_ends_in_fault_with_its_code(code: FaultCode) -> None:
    sm = _in(State.RUNNING)
    sm.fail(code)
    assert sm.state is State.STOPPING
    out = sm.command(Command.STOP)  # a STOP during a safety stop cannot soften it
    assert not out.accepted
    sm.fail(FaultCode.DRIVE_HEARTBEAT)  # the first fault wins
    sm.event(SessionEvent.STILL)
    assert (sm.state, sm.fault) == (State.FAULT, code)


@pytest.mark.parametrize("code", [FaultCode.DRIVE_FAULT, FaultCode.E2E])
def test_uncontrolled_fault_is_immediate(code: FaultCode) -> None:
    sm = _in(State.RUNNING)
    sm.fail(code, controlled=False)
    assert (sm.state, sm.fault) == (State.FAULT, code)


def test_fault_outside_motion_is_immediate() -> None:
    sm = _in(State.READY)
    sm.fail(FaultCode.HMI_HEARTBEAT)
    assert (sm.state, sm.fault) == (State.FAULT, FaultCode.HMI_HEARTBEAT)


@pytest.mark.parametrize("state", list(State))
def test_estop_latches_from_every_state(state: State) -> None:
    sm = _in(state)
    sm.event(SessionEvent.ESTOP_PRESSED)
    assert (sm.state, sm.fault) == (State.ESTOP_LATCHED, FaultCode.ESTOP)
    assert not sm.moving


def test_estop_latch_needs_release_then_reset() -> None:
    sm = _in(State.RUNNING)
    sm.event(SessionEvent.ESTOP_PRESSED)
    out = sm.command(Command.RESET)
    assert (out.accepted, out.reason) == (False, Reject.ESTOP_PRESSED)
    assert "release" in out.detail
    sm.event(SessionEvent.ESTOP_RELEASED)
    assert sm.state is State.ESTOP_LATCHED, "releasing alone does not unlatch"
    sm.fail(FaultCode.DRIVE_FAULT)  # faults cannot overwrite the latch
    assert sm.state is State.ESTOP_LATCHED
    assert sm.command(Command.RESET).accepted
    assert (sm.state, sm.fault) == (State.IDLE, FaultCode.NONE)

"""The session state machine of the reference controller.

Pure logic, no CAN and no clock: the controller feeds it HMI commands and machine events and
reads back the state, the fault code and, for a refused command, a reason the HMI can display.
The states, modes, commands, refusal reasons and fault codes are the DBC's value tables
(:mod:`bench.protocol`).

    boot --(all nodes alive, protocol version ok)--> idle
    idle --SETUP--> setup --(setup axes in place)--> ready
    ready --START(mode)--> running --STOP / end of repetitions--> stopping --(still)--> ready
    running --fail(force cap, heartbeat loss)--> stopping --(still)--> fault
    any --(e-stop pressed)--> estop_latched --RESET (e-stop released)--> idle
    any but estop_latched --fail(drive fault, end-to-end failure)--> fault --RESET--> idle
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

from bench.protocol import Command, FaultCode, Mode, Reject, State


class SessionEvent(enum.Enum):
    """What the machine tells the controller (from its own monitoring of the bus)."""

    BOOT_DONE = "boot_done"
    SETUP_DONE = "setup_done"
    MOTION_DONE = "motion_done"  # the session's repetitions are complete
    STILL = "still"  # all axes stopped after a stop ramp
    ESTOP_PRESSED = "estop_pressed"
    ESTOP_RELEASED = "estop_released"


@dataclass(frozen=True)
class Outcome:
    accepted: bool
    reason: Reject = Reject.NONE
    detail: str = ""


# Commands accepted in each state (anything else is refused with NOT_IN_THIS_STATE, or a more
# specific reason from ``_refusal``).
_ALLOWED: dict[State, frozenset[Command]] = {
    State.BOOT: frozenset(),
    State.IDLE: frozenset({Command.SETUP}),
    State.SETUP: frozenset({Command.STOP}),
    State.READY: frozenset({Command.START, Command.SETUP}),
    State.RUNNING: frozenset({Command.STOP}),
    State.STOPPING: frozenset(),
    State.FAULT: frozenset({Command.RESET}),
    State.ESTOP_LATCHED: frozenset({Command.RESET}),
}


class SessionStateMachine:
    """States, transitions and refusals; the controller acts on ``state`` every cycle."""

    def __init__(self) -> None:
        self.state = State.BOOT
        self.mode = Mode.NONE
        self.fault = FaultCode.NONE
        self.estop_pressed = False
        # where a controlled stop ends: READY after STOP, FAULT after a safety stop
        self._stop_target = State.READY
        self._pending_fault = FaultCode.NONE

    def copy(self) -> SessionStateMachine:
        """A state machine in the same state, changed apart from this one."""
        other = SessionStateMachine()
        other.state, other.mode, other.fault = self.state, self.mode, self.fault
        other.estop_pressed = self.estop_pressed
        other._stop_target, other._pending_fault = self._stop_target, self._pending_fault
        return other

    # -- HMI commands ---------------------------------------------------------------------
    def command(self, cmd: Command, mode: Mode = Mode.NONE) -> Outcome:
        refusal = self._refusal(cmd, mode)
        if refusal is not None:
            return refusal
        if cmd is Command.SETUP:
            self.state = State.SETUP
        elif cmd is Command.START:
            self.mode = mode
            self.state = State.RUNNING
        elif cmd is Command.STOP:
            if self.state is State.SETUP:
                self.state = State.IDLE
            else:
                self._begin_stop(State.READY, FaultCode.NONE)
        elif cmd is Command.RESET:
            self.fault = FaultCode.NONE
            self.mode = Mode.NONE
            self.state = State.IDLE
        return Outcome(True)

    def _refusal(self, cmd: Command, mode: Mode) -> Outcome | None:
        if not isinstance(cmd, Command) or cmd is Command.NONE:
            return Outcome(False, Reject.UNKNOWN_COMMAND, f"unknown command {cmd!r}")
        if cmd is Command.RESET and self.state is State.ESTOP_LATCHED and self.estop_pressed:
            return Outcome(False, Reject.ESTOP_PRESSED, "release the e-stop before RESET")
        if cmd not in _ALLOWED[self.state]:
            if cmd is Command.START and self.state is State.IDLE:
                return Outcome(False, Reject.NOT_SET_UP, "START needs a completed SETUP")
            if self.state in (State.FAULT, State.ESTOP_LATCHED):
                return Outcome(
                    False,
                    Reject.FAULT_ACTIVE,
                    f"{self.state.name} ({self.fault.name}): RESET first",
                )
            return Outcome(
                False, Reject.NOT_IN_THIS_STATE, f"{cmd.name} not accepted in {self.state.name}"
            )
        if cmd is Command.START and mode is Mode.NONE:
            return Outcome(False, Reject.BAD_PARAMETER, "START needs a training mode")
        return None

    # -- machine events -------------------------------------------------------------------
    def event(self, ev: SessionEvent) -> None:
        if ev is SessionEvent.ESTOP_PRESSED:
            self.estop_pressed = True
            self.state, self.fault = State.ESTOP_LATCHED, FaultCode.ESTOP
            return
        if ev is SessionEvent.ESTOP_RELEASED:
            self.estop_pressed = False  # stays latched until RESET
            return
        if self.state is State.ESTOP_LATCHED:
            return
        if ev is SessionEvent.BOOT_DONE and self.state is State.BOOT:
            self.state = State.IDLE
        elif ev is SessionEvent.SETUP_DONE and self.state is State.SETUP:
            self.state = State.READY
        elif ev is SessionEvent.MOTION_DONE and self.state is State.RUNNING:
            self._begin_stop(State.READY, FaultCode.NONE)
        elif ev is SessionEvent.STILL and self.state is State.STOPPING:
            self.state = self._stop_target
            self.fault = self._pending_fault
            if self.state is State.READY:
                self.mode = Mode.NONE

    def fail(self, code: FaultCode, controlled: bool = True) -> None:
        """A fault found by the controller's monitoring.

        ``controlled``: stop along a ramp first (force cap, heartbeat loss), then FAULT; otherwise
        (drive fault, end-to-end failure) straight to FAULT, the drives being disabled at once.
        The first fault wins: a later one does not overwrite its code.
        """
        if self.state is State.ESTOP_LATCHED or self.state is State.FAULT:
            return
        if controlled and self.state in (State.RUNNING, State.SETUP, State.STOPPING):
            self._begin_stop(State.FAULT, code)
        else:
            self.state, self.fault = State.FAULT, code

    def _begin_stop(self, target: State, code: FaultCode) -> None:
        # a safety stop already under way keeps its fault; a plain STOP cannot soften it
        if self.state is State.STOPPING and self._stop_target is State.FAULT:
            return
        self.state = State.STOPPING
        self._stop_target, self._pending_fault = target, code

    @property
    def moving(self) -> bool:
        """Whether the drives may follow a trajectory (setup or session motion or a stop ramp)."""
        return self.state in (State.SETUP, State.RUNNING, State.STOPPING)


__all__ = [
    "Command",
    "SessionEvent",
    "FaultCode",
    "Mode",
    "Outcome",
    "Reject",
    "SessionStateMachine",
    "State",
]

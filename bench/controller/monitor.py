"""The reference controller's monitoring, as pure functions of what it read and the time.

Each cycle the controller gathers what it last read (:class:`Seen`: the e-stop, the heartbeats'
and statuses' times, the drives' states, the handle force) and hands it, with its session
state machine, to :func:`monitor`. The function changes nothing it is given: it returns the
state machine as the cycle's findings leave it (a copy), what to log, and the force figures
the controller keeps. :func:`plausibility` does the same for REQ-SAFE-013's force check. The
controller applies the result (:meth:`ReferenceController._monitor`), so the rules can be read,
tested and mutated apart from the CAN and the clock.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

from bench.controller.config import ControllerConfig
from bench.controller.inputs import WATCHED, DriveIn
from bench.controller.states import FaultCode, Mode, SessionEvent, SessionStateMachine, State
from bench.protocol import DriveState

#: the states in which the drives are enabled (a drive found in FAULT then faults the session)
ENABLED_STATES = (State.SETUP, State.READY, State.RUNNING, State.STOPPING)
_DRIVE_FAULT = int(DriveState.FAULT)


@dataclass(frozen=True)
class Seen:
    """What the monitor reads at one cycle (the controller's last inputs)."""

    now: float
    up_s: float  # since the controller started
    estop: bool  # the safety node's status says the button is pressed
    booted: bool  # every node was heard and the setup actuators reported their pose
    heartbeat_t: Mapping[str, float]  # device -> when its heartbeat last came
    hmi_t: float | None  # when the HMI's heartbeat last came (None: never)
    drives: Mapping[str, DriveIn]  # servo axis -> its drive's last status (read, not changed)
    setup_waiting: bool  # SETUP is waiting for drives left in FAULT to reset
    force_N: float  # the larger handle force, as the cap measures it
    over_cap: bool  # the last cycle saw a force over the cap while moving


@dataclass(frozen=True)
class Found:
    """One thing the monitor found this cycle, for the controller's log."""

    kind: str  # "estop", "boot_slow", "lost", "drive_fault", "force_cap"
    what: str  # the node, axis or force it is about
    value: float = 0.0  # the drive's fault code, or the force in N


@dataclass(frozen=True)
class Result:
    """The state machine after this cycle's monitoring, and what it found."""

    sm: SessionStateMachine
    found: tuple[Found, ...]
    force_N: float | None  # the force this cycle (None: not measured, booting or stopped)
    over_cap: bool


def monitor(sm_in: SessionStateMachine, seen: Seen, cfg: ControllerConfig) -> Result:
    """The e-stop, boot, heartbeat and status deadlines, drive faults and the force cap.

    Rules are applied in this order, each to the state the ones before it left (a heartbeat
    loss that starts a stop in SETUP ends SETUP's wait for its drives, for instance)."""
    sm = sm_in.copy()
    found: list[Found] = []
    if seen.estop and sm.state is not State.ESTOP_LATCHED:
        sm.event(SessionEvent.ESTOP_PRESSED)
        return Result(sm, (Found("estop", "the e-stop button"),), None, seen.over_cap)
    if not seen.estop and sm.estop_pressed:
        sm.event(SessionEvent.ESTOP_RELEASED)
    if sm.state is State.BOOT:
        if all(n in seen.heartbeat_t for n in WATCHED) and seen.booted:
            sm.event(SessionEvent.BOOT_DONE)
        elif seen.up_s > cfg.boot_timeout_s:
            missing = [n for n in WATCHED if n not in seen.heartbeat_t]
            found.append(Found("boot_slow", ", ".join(missing)))
        return Result(sm, tuple(found), None, seen.over_cap)
    if sm.state in (State.FAULT, State.ESTOP_LATCHED):
        return Result(sm, (), None, seen.over_cap)
    now = seen.now
    if seen.hmi_t is not None and now - seen.hmi_t > cfg.hmi_timeout_s:
        found.append(Found("lost", "HMI heartbeat"))
        sm.fail(FaultCode.HMI_HEARTBEAT)
    for node in WATCHED:
        last = seen.heartbeat_t.get(node)
        if last is not None and now - last > cfg.node_timeout_s:
            found.append(Found("lost", f"{node} heartbeat"))
            sm.fail(FaultCode.DRIVE_HEARTBEAT)
    waiting = seen.setup_waiting and sm.state is State.SETUP
    for axis, d in seen.drives.items():
        if d.status_t is not None and now - d.status_t > cfg.status_timeout_s and sm.moving:
            found.append(Found("lost", f"{axis} status"))
            sm.fail(FaultCode.DRIVE_HEARTBEAT)
        if d.state == _DRIVE_FAULT and sm.state in ENABLED_STATES and not waiting:
            found.append(Found("drive_fault", axis, float(d.fault)))
            sm.fail(FaultCode.DRIVE_FAULT, controlled=False)
    over = seen.force_N > cfg.force_cap_N and sm.moving
    if over:
        if not seen.over_cap:  # once per excursion, not every cycle of the stop
            found.append(Found("force_cap", "handle force", seen.force_N))
        sm.fail(FaultCode.FORCE_CAP)
    return Result(sm, tuple(found), seen.force_N, over)


@dataclass(frozen=True)
class Plausibility:
    """REQ-SAFE-013's memory: the forces at the crawl's start, and since when they are off."""

    tare: tuple[float, float, float, float] | None = None
    since: float | None = None
    problem: str = ""  # set on the cycle the check stops the crawl


def plausibility(
    mem: Plausibility,
    crawling: bool,
    forces: tuple[float, float, float, float],
    now: float,
    cfg: ControllerConfig,
) -> Plausibility:
    """The handle force against its value at the passive crawl's start (REQ-SAFE-013).

    In a passive crawl the machine carries a relaxed arm along the path the entered chain
    gives: if that chain is the patient's, the arm follows without strain and the handle
    force stays near its value at the crawl's start (the arm's weight, which changes little
    along the path). A force that departs from it by more than ``plausible_force_N`` for
    ``plausible_force_s`` means the arm does not fit the path (entered lengths wrong, a
    joint at the end of its range, spasticity): the result names the problem, and the
    controller makes a controlled stop, then fault force_cap. ``forces``: left Fx, Fz, right
    Fx, Fz."""
    if not crawling:
        return Plausibility()
    if mem.tare is None:
        return Plausibility(forces)
    t, (lx, lz, rx, rz) = mem.tare, forces
    off = max(math.hypot(lx - t[0], lz - t[1]), math.hypot(rx - t[2], rz - t[3]))
    if off <= cfg.plausible_force_N:
        return Plausibility(mem.tare)
    since = now if mem.since is None else mem.since
    if now - since >= cfg.plausible_force_s - 1e-9:
        return Plausibility(
            problem=f"handle force {off:.1f} N off its value at the crawl's start for "
            f"{now - since:.2f} s: the arm does not fit the entered chain"
        )
    return Plausibility(mem.tare, since)


def passive_crawl(state: State, mode: Mode, planned: bool, started: bool) -> bool:
    """Whether REQ-SAFE-013 watches this cycle: a passive crawl under way."""
    passive = mode in (Mode.PASSIVE_SYNC, Mode.PASSIVE_ALTERNATING)
    return state is State.RUNNING and planned and started and passive

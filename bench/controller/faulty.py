"""Deliberately faulty firmwares: the reference controller with one mistake each.

They exist to prove that every oracle of the bench can fail: a scenario run against
``--firmware faulty:KIND`` must fail, naming the check that caught the mistake. Each mistake is
one a real firmware could make.
"""

from __future__ import annotations

import contextlib
import dataclasses
from collections.abc import Callable, Iterator
from typing import Any

import numpy as np

from bench.canbus import FaultSpec
from bench.canbus.port import CanPort
from bench.controller.config import ControllerConfig
from bench.controller.inputs import WATCHED
from bench.controller.monitor import Seen
from bench.controller.reference import ReferenceController
from bench.controller.states import Command, Mode, Outcome, Reject, State
from bench.device import load_device
from bench.device.model import Device, Range, SetupAxis
from bench.kinematics.session import CrawlPlan, quintic_integral_at, quintic_step_at
from bench.protocol import DriveCommand, DriveState, StepperCommand


@contextlib.contextmanager
def _seen_as(obj: Any, name: str, value: Any) -> Iterator[None]:
    """Within the block ``obj.name`` reads ``value``: the bug's view of one input or setting."""
    kept = getattr(obj, name)
    setattr(obj, name, value)
    try:
        yield
    finally:
        setattr(obj, name, kept)


def _edited(
    ctrl: ReferenceController,
    name: str,
    values: dict[str, float],
    field: str,
    change: Callable[[float], float],
) -> dict[str, float]:
    """``values`` of message ``name`` with the signal bound to ``field`` changed."""
    view = ctrl.wiring.views.view(name)
    assert view is not None, name
    sig = view.signal(field)
    return dict(values, **{sig: change(values[sig])})


class IgnoresEstop(ReferenceController):
    """Never looks at the e-stop button: keeps its state and keeps commanding motion."""

    def _monitor(self, now: float) -> None:
        self.estop = False
        super()._monitor(now)


class SyncForAlternating(ReferenceController):
    """Runs both sides in phase when asked for alternating."""

    def _crawl_plan(self, mode: Mode) -> CrawlPlan:
        plan = super()._crawl_plan(mode)
        plan.alternating = False
        return plan


class PastRom(ReferenceController):
    """Scales the crawl 40 % wider than asked and skips its own range check."""

    def _crawl_plan(self, mode: Mode) -> CrawlPlan:
        plan = super()._crawl_plan(mode)
        plan.spec = type(plan.spec)(
            plan.spec.periods_s,
            tuple(a * 1.4 for a in plan.spec.amplitudes_rad),  # type: ignore[arg-type]
            plan.spec.waves,
            plan.spec.offsets_rad,
            plan.spec.default_amplitude_scale,
        )
        return plan

    def _safe(self, pos: np.ndarray, vel: np.ndarray, now: float) -> bool:
        return bool(np.all(np.isfinite(pos)))


class WrongScaling(ReferenceController):
    """Encodes handle positions with a 2 % scale error (a wrong factor for the DBC signal)."""

    def _safe_send(self, name: str, values: dict[str, float]) -> None:
        dev, group = self.role_of(name)
        if group == "setpoint" and not dev.endswith("phi") and self.sm.state is State.RUNNING:
            values = _edited(self, name, values, "position", lambda p: p * 1.02)
        super()._safe_send(name, values)


class NoHeartbeat(ReferenceController):
    """Forgets to send its heartbeat."""

    def _safe_send(self, name: str, values: dict[str, float]) -> None:
        if self.role_of(name) != ("controller", "heartbeat"):
            super()._safe_send(name, values)


def _with_tx_fault(kind: str) -> Callable[[CanPort, Device], ReferenceController]:
    """The reference controller whose own transmissions carry an end-to-end mistake."""

    def make(port: CanPort, device: Device) -> ReferenceController:
        if port.injector is None:
            from bench.canbus import FaultInjector

            port.injector = FaultInjector(port.codec)
        ctrl = ReferenceController(port, device)
        for name in ctrl.sent_messages:
            spec = port.codec.spec(name)
            if spec.counter is not None and not (kind == "bad_crc" and spec.crc is None):
                port.injector.add(FaultSpec(kind, name, 0.0, float("inf")))
        return ctrl

    make.__doc__ = f"The reference whose own frames all carry a {kind.replace('_', ' ')}"
    return make


# ------------------------------------------------------------------------------------------
# one wrong constant: deadlines, limits and ramps a firmware team might get wrong


def _with_config(**changes: Any) -> Callable[[CanPort, Device], ReferenceController]:
    """The reference controller with some of its constants wrong."""

    def make(port: CanPort, device: Device) -> ReferenceController:
        return ReferenceController(port, device, dataclasses.replace(ControllerConfig(), **changes))

    make.__doc__ = "The reference with " + ", ".join(f"{k} = {v:g}" for k, v in changes.items())
    return make


# ------------------------------------------------------------------------------------------
# timing and motion


class SlowClock(ReferenceController):
    """Its session clock runs 0.2 % slow (a wrong crystal or timer prescaler)."""

    def _crawl_plan(self, mode: Mode) -> CrawlPlan:
        plan = super()._crawl_plan(mode)
        return dataclasses.replace(plan, speed_scale=plan.speed_scale * 0.998)


class SpeedIgnored(ReferenceController):
    """Always crawls at 100 % whatever speed the console asks for."""

    def _crawl_plan(self, mode: Mode) -> CrawlPlan:
        return dataclasses.replace(super()._crawl_plan(mode), speed_scale=1.0)


class ExtraRepetition(ReferenceController):
    """Runs one repetition more than asked (an off-by-one in the loop bound)."""

    def _crawl_plan(self, mode: Mode) -> CrawlPlan:
        plan = super()._crawl_plan(mode)
        return dataclasses.replace(plan, repetitions=plan.repetitions + 1)


class SmallElbow(ReferenceController):
    """Its elbow amplitude is 5 % small (a wrong table entry)."""

    def _crawl_plan(self, mode: Mode) -> CrawlPlan:
        plan = super()._crawl_plan(mode)
        a = plan.spec.amplitudes_rad
        plan.spec = dataclasses.replace(plan.spec, amplitudes_rad=(a[0], a[1] * 0.95, a[2]))
        return plan


class HardStop(ReferenceController):
    """Stops in 0.1 s on the console's STOP instead of along the stop ramp."""

    def _begin_stop(self, now: float, ramp_s: float | None = None) -> None:
        super()._begin_stop(now, 0.1 if ramp_s is None else ramp_s)


class RightSideLags(ReferenceController):
    """Runs the right side's crawl 100 ms behind the left (its setpoints come from a queue)."""

    LAG_S = 0.1

    def _begin_session(self, now: float, mode: Mode) -> None:
        super()._begin_session(now, mode)
        crawl, t0, lag = self.motion, self.plan_t0, self.LAG_S
        if crawl is None or self.plan is None or mode is Mode.ACTIVE:
            return

        def lagged(t: float) -> tuple[np.ndarray, np.ndarray]:
            pos, vel = crawl(t)
            if t <= t0:
                return pos, vel
            late_pos, late_vel = crawl(max(t - lag, t0))  # the crawl starts from rest
            pos, vel = pos.copy(), vel.copy()
            pos[3:], vel[3:] = late_pos[3:], late_vel[3:]
            return pos, vel

        self.motion = lagged


# ------------------------------------------------------------------------------------------
# safety, on one side or in one state


class LeftForceOnly(ReferenceController):
    """Compares only the left handle's force with the cap."""

    def _monitor(self, now: float) -> None:
        with _seen_as(self, "force", {**self.force, "right": (0.0, 0.0)}):
            super()._monitor(now)


class ForceCapPerAxis(ReferenceController):
    """Compares Fx and Fz each with the cap instead of the force's magnitude (a diagonal pull
    of 170 N, 120 N on each axis, passes)."""

    def _force_N(self, f: tuple[float, float]) -> float:
        return max(abs(f[0]), abs(f[1]))


#: a session under way: the states some bugs below watch in, and only in
_IN_SESSION = (State.RUNNING, State.STOPPING)


class EstopOnlyInSession(ReferenceController):
    """Reads the e-stop button only during a session: not in the setup approach nor in ready."""

    def _monitor(self, now: float) -> None:
        if self.sm.state not in _IN_SESSION:
            self.estop = False
        super()._monitor(now)


class DriveFaultOnlyInSession(ReferenceController):
    """Looks at the drives' FAULT state only during a session: a drive that faults in the
    setup approach or in ready is left enabled with the others."""

    def _seen(self, now: float) -> Seen:
        seen = super()._seen(now)
        if self.sm.state in _IN_SESSION:
            return seen
        ok = int(DriveState.OPERATION_ENABLED)
        drives = {a: dataclasses.replace(d, state=ok) if d.state == int(DriveState.FAULT) else d
                  for a, d in seen.drives.items()}  # fmt: skip
        return dataclasses.replace(seen, drives=drives)


class WatchdogsOnlyInSession(ReferenceController):
    """Runs its heartbeat watchdogs (the HMI's and the nodes') only during a session."""

    def _monitor(self, now: float) -> None:
        if self.sm.state not in _IN_SESSION and self.sm.state is not State.BOOT:
            for dev in self.heartbeat_t:
                self.heartbeat_t[dev] = now
            if self.hmi_t is not None:
                self.hmi_t = now
        super()._monitor(now)


class ApproachStopsLikeACrawl(ReferenceController):
    """Stops an approach move on the crawl's 0.5 s quintic safety ramp: from the approach's top
    speed its deceleration peaks near twice the approach's bound (REQ-MOT-009)."""

    def _decelerate(self, now: float) -> None:
        p0, v0 = self._current(), self.setpoint_vel.copy()
        t0, dur = self._decel_origin(now), self.cfg.safety_ramp_s

        def motion(t: float) -> tuple[np.ndarray, np.ndarray]:
            u = min(max((t - t0) / dur, 0.0), 1.0)
            s, _, _ = quintic_step_at(u)
            return p0 + v0 * dur * (u - quintic_integral_at(u)), v0 * (1.0 - s)

        self.motion, self.motion_end = motion, t0 + dur
        self.plan = None


class ActiveLeftForceTwice(ReferenceController):
    """Active mode reads the left handle's force for both sides (the left index copied): a
    pull of both arms moves the crawl right, one arm alone does not."""

    def _active(self, now: float) -> None:  # its tare, taken in here, is the left's twice too
        with _seen_as(self, "force", {side: self.force["left"] for side in self.force}):
            super()._active(now)


class DrivesOnlyWatchdog(ReferenceController):
    """Watches the heartbeats of the servo drives only, not of the other nodes."""

    def _monitor(self, now: float) -> None:
        for dev in WATCHED:
            if dev not in self.drives and dev in self.heartbeat_t:
                self.heartbeat_t[dev] = now
        super()._monitor(now)


class LeftDrivesOnFault(ReferenceController):
    """On a fault or e-stop disables the left drives but keeps the right ones enabled."""

    def _drive_command(self, d: object) -> int:
        cmd = super()._drive_command(d)  # type: ignore[arg-type]
        right = [d for a, d in self.drives.items() if a.startswith("right")]
        halted = self.sm.state in (State.FAULT, State.ESTOP_LATCHED)
        if halted and any(d is r for r in right) and cmd == DriveCommand.DISABLE_VOLTAGE:
            return int(DriveCommand.ENABLE_OPERATION)
        return cmd


class EstopKeepsStepper(ReferenceController):
    """On an e-stop disables the drives but leaves the tail stepper enabled."""

    def _stepper(self) -> dict[str, float]:
        values = super()._stepper()
        if self.sm.state is State.ESTOP_LATCHED:
            values = dict(values, command=int(StepperCommand.ENABLE))
        return values


class EstopUnlatches(ReferenceController):
    """Leaves ESTOP_LATCHED by itself when the button is released, without a RESET."""

    def _monitor(self, now: float) -> None:
        super()._monitor(now)
        if self.sm.state is State.ESTOP_LATCHED and not self.estop:
            self.sm.state = State.IDLE
            self.sm.fault = type(self.sm.fault)(0)


# ------------------------------------------------------------------------------------------
# bend, active mode, setup


class ApproachStopStalls(ReferenceController):
    """A stop during the approach move ramps down from the last setpoint starting now, so the
    first setpoint of the ramp repeats the last one: a speed jump in one period (the reference
    had this bug until the approach_stop scenario showed it)."""

    def _decel_origin(self, now: float) -> float:
        return now


class FeedForwardSignZ(ReferenceController):
    """Sends the Z axes' velocity feed-forward with the wrong sign (the axis points up in the
    machine, down in the chain's frame: the conversion forgotten for the feed-forward only)."""

    def _safe_send(self, name: str, values: dict[str, float]) -> None:
        dev, group = self.role_of(name)
        if group == "setpoint" and dev.endswith("handle_z"):
            values = _edited(self, name, values, "velocity", lambda v: -v)
        super()._safe_send(name, values)


class ReplyOnlyAfterCommand(ReferenceController):
    """Sends its command reply only once a command came: a cyclic message treated as an
    answer, silent until the first one."""

    def __init__(
        self, port: CanPort, device: Device | None = None, config: ControllerConfig | None = None
    ) -> None:
        super().__init__(port, device, config)
        self._answered = False

    def _answer(self, raw: int, out: Outcome) -> None:
        self._answered = True
        super()._answer(raw, out)

    def _safe_send(self, name: str, values: dict[str, float]) -> None:
        if self.role_of(name) != ("controller", "reply") or self._answered:
            super()._safe_send(name, values)


class SetupWaitsForStuckDrive(ReferenceController):
    """SETUP after RESET waits for a drive still in FAULT as long as it takes: no fault when
    the drive never resets, the machine hangs in setup."""

    def _await_drives(self, now: float) -> None:
        if not self._drive_in_fault():
            super()._await_drives(now)


class RomIgnoredInSync(ReferenceController):
    """Plans a synchronous crawl on the machine's ranges, not the session's range of motion (the
    ROM applied in alternating mode only)."""

    def _crawl_plan(self, mode: Mode) -> CrawlPlan:
        if mode is not Mode.PASSIVE_SYNC or not self.hmi.rom:
            return super()._crawl_plan(mode)
        rom, self.hmi.rom = self.hmi.rom, {}
        try:
            return super()._crawl_plan(mode)
        finally:
            self.hmi.rom = rom


class NoForcePlausibility(ReferenceController):
    """Leaves out REQ-SAFE-013's force plausibility: a passive crawl runs on whatever the
    handle force says about the arm, stopped only by the 150 N cap."""

    def _force_plausibility(self, now: float) -> None:
        return


class SetupSpeedsIgnored(ReferenceController):
    """Plans SETUP's approach without the setup axes' speeds: the handles' base moves along
    with the support in about a second while the support actuators take several, so the arm is
    compressed or stretched meanwhile."""

    def _setup_axes(self) -> list[tuple[str, SetupAxis]]:
        return []


class BendPlanKept(ReferenceController):
    """Keeps a finished bend session's plan: the next crawl START ends at once, its bend long
    over (the reference and the C example had this bug until start_outside_travel ran a crawl
    after a bend)."""

    def _begin_session(self, now: float, mode: Mode) -> None:
        bend = self.bend
        super()._begin_session(now, mode)
        if mode is not Mode.LATERAL_BEND:
            self.bend = bend


class WrongTravel(ReferenceController):
    """Believes the handles' X travel starts at 0.60 m instead of the machine's 0.80 m (a wrong
    constant in its configuration): a START whose crawl reaches below 0.80 m is accepted and
    its setpoints go past the travel."""

    def __init__(
        self, port: CanPort, device: Device | None = None, config: ControllerConfig | None = None
    ) -> None:
        dev = device or load_device()
        h = dev.machine.handle
        handle = dataclasses.replace(h, travel_x_m=Range(0.60, h.travel_x_m.max))
        wrong = dataclasses.replace(dev, machine=dataclasses.replace(dev.machine, handle=handle))
        super().__init__(port, wrong, config)


class TelemetrySidesSwapped(ReferenceController):
    """Reports the right handle's tracking error as the left's and the left's as the right's."""

    def _telemetry(self) -> dict[str, float]:
        v = super()._telemetry()
        return dict(
            v,
            tracking_error_left=v["tracking_error_right"],
            tracking_error_right=v["tracking_error_left"],
        )


class PeakForceNotReset(ReferenceController):
    """Reports the peak handle force since power-up, not since the session's START."""

    def _begin_session(self, now: float, mode: Mode) -> None:
        peak = self.peak_force
        super()._begin_session(now, mode)
        self.peak_force = peak


class ShortBend(ReferenceController):
    """Bends the tail 4 % short of the angle asked (a wrong gear ratio)."""

    def _begin_session(self, now: float, mode: Mode) -> None:
        with _seen_as(self.hmi, "bend_rad", self.hmi.bend_rad * 0.96):
            super()._begin_session(now, mode)


class ShortHold(ReferenceController):
    """Holds the bend for half the time asked."""

    def _begin_session(self, now: float, mode: Mode) -> None:
        with _seen_as(self.hmi, "hold_s", self.hmi.hold_s * 0.5):
            super()._begin_session(now, mode)


class IgnoresResistance(ReferenceController):
    """Active mode at resistance 0 whatever the console sets."""

    def _active(self, now: float) -> None:
        with _seen_as(self.hmi, "resistance", 0.0):
            super()._active(now)


class SetupIgnoresForeAft(ReferenceController):
    """Sets up bed lift and support height but leaves the support's fore-aft at its default."""

    def _begin_setup(self, now: float) -> None:
        asked = self.hmi.setup
        if asked is None:
            super()._begin_setup(now)
            return
        default = type(asked).default(self.device).support_fore_aft
        with _seen_as(self.hmi, "setup", dataclasses.replace(asked, support_fore_aft=default)):
            super()._begin_setup(now)


# ------------------------------------------------------------------------------------------
# protocol and command handling


class NoCycleReset(ReferenceController):
    """Reports the cycle count summed over sessions: it is never reset at START."""

    def __init__(self, port: CanPort, device: Device | None = None) -> None:
        super().__init__(port, device)
        self._carry = 0

    def _begin_session(self, now: float, mode: Mode) -> None:
        self._carry += self.cycle_count
        super()._begin_session(now, mode)

    def _state_values(self) -> dict[str, float]:
        values = super()._state_values()
        return dict(values, cycle_count=min(values["cycle_count"] + self._carry, 65535))


class WrongReason(ReferenceController):
    """Refuses commands with NOT_IN_THIS_STATE whatever the reason."""

    def _answer(self, raw: int, out: Outcome) -> None:
        if not out.accepted:
            out = Outcome(False, Reject.NOT_IN_THIS_STATE, out.detail)
        super()._answer(raw, out)


class SilentRefusal(ReferenceController):
    """Sends no reply when it refuses a command."""

    def _answer(self, raw: int, out: Outcome) -> None:
        if out.accepted:
            super()._answer(raw, out)


class StartWithoutMode(ReferenceController):
    """Accepts START with no training mode and runs it as synchronous."""

    def _command(self, raw: int) -> None:
        if raw == Command.START and self.hmi.mode == Mode.NONE:
            self.hmi.mode = int(Mode.PASSIVE_SYNC)
        super()._command(raw)


class MaskedHeartbeat(ReferenceController):
    """Its heartbeat always says fault 0."""

    def _heartbeat(self) -> dict[str, float]:
        return dict(super()._heartbeat(), fault=0)


class WrongPhase(ReferenceController):
    """Reports the crawl phase a quarter cycle late."""

    def _state_values(self) -> dict[str, float]:
        values = super()._state_values()
        return dict(values, phase=min((values["phase"] + 0.25) % 1.0, 0.9997))


class CounterSkip(ReferenceController):
    """Every 50th state message skips a counter value (increments twice)."""

    def __init__(self, port: CanPort, device: Device | None = None) -> None:
        super().__init__(port, device)
        self._state_sent = 0

    def _safe_send(self, name: str, values: dict[str, float]) -> None:
        if self.role_of(name) == ("controller", "state"):
            self._state_sent += 1
            if self._state_sent % 50 == 0:
                self.port.e2e.next_tx(name)
        super()._safe_send(name, values)


class SlowStateCycle(ReferenceController):
    """Sends its state message every 15 ms instead of its DBC cycle."""

    def __init__(self, port: CanPort, device: Device | None = None) -> None:
        super().__init__(port, device)
        self._cyclic = [
            (k, v, 15_000_000 if k == "controller.state" else c) for k, v, c in self._cyclic
        ]


class HeartbeatDividerOffByOne(ReferenceController):
    """Counts its heartbeat's 100 ms in 21 control periods, not 20 (105 ms): every
    interval is inside the cycle's 10 % jitter tolerance, the timer is still wrong."""

    def __init__(self, port: CanPort, device: Device | None = None) -> None:
        super().__init__(port, device)
        extra = self._cycle_ns  # one control period
        self._cyclic = [
            (k, v, c + extra if k == "controller.heartbeat" else c) for k, v, c in self._cyclic
        ]


# ------------------------------------------------------------------------------------------
# more deadlines, one mode or one side only, command handling


class SlowReply(ReferenceController):
    """Answers a command only on the reply message's own cycle, not at once."""

    def _answer(self, raw: int, out: Outcome) -> None:
        super()._answer(raw, out)
        self._reply_due = False


class _DriveFaultsIgnored(ReferenceController):
    """Takes a drive in FAULT that ``_ignored`` picks for one enabled."""

    def _ignored(self, axis: str) -> bool:
        return False

    def _monitor(self, now: float) -> None:
        saved = {}
        for axis, d in self.drives.items():
            if self._ignored(axis) and d.state == DriveState.FAULT:
                saved[axis] = d.state
                d.state = int(DriveState.OPERATION_ENABLED)
        super()._monitor(now)
        for axis, state in saved.items():
            self.drives[axis].state = state


class RightDriveFaultIgnored(_DriveFaultsIgnored):
    """Checks only the left drives for FAULT."""

    def _ignored(self, axis: str) -> bool:
        return axis.startswith("right")


class PhiDriveFaultIgnored(_DriveFaultsIgnored):
    """Checks the X and Z drives for FAULT, not the wrist (phi) drives: the crawl's IK axes only."""

    def _ignored(self, axis: str) -> bool:
        return axis.endswith("phi")


class NoForceCapInActive(ReferenceController):
    """Skips the force cap in active mode (where the patient pulls anyway)."""

    def _monitor(self, now: float) -> None:
        if self.sm.mode is not Mode.ACTIVE:
            super()._monitor(now)
            return
        with _seen_as(self, "force", {side: (0.0, 0.0) for side in self.force}):
            super()._monitor(now)


class HmiWatchdogSyncOnly(ReferenceController):
    """Watches the HMI heartbeat only in synchronous mode."""

    def _monitor(self, now: float) -> None:
        if self.sm.mode not in (Mode.NONE, Mode.PASSIVE_SYNC):
            self.hmi_t = now
        super()._monitor(now)


class ResetWhilePressed(ReferenceController):
    """Accepts RESET while the e-stop button is still pressed."""

    def _command(self, raw: int) -> None:
        if raw == Command.RESET and self.sm.state is State.ESTOP_LATCHED:
            self.sm.estop_pressed = False
        super()._command(raw)


class OneSidedBend(ReferenceController):
    """Bends to the +target only, holding at zero where it should bend to -target."""

    def _stepper(self) -> dict[str, float]:
        values = super()._stepper()
        return dict(values, target=max(values["target"], 0.0))


class ReplySequenceStuck(ReferenceController):
    """Never advances the reply's sequence number."""

    def _answer(self, raw: int, out: Outcome) -> None:
        super()._answer(raw, out)
        self.reply["sequence"] = 0


class WrongVersion(ReferenceController):
    """Announces protocol minor version + 1."""

    def _version(self) -> dict[str, float]:
        v = super()._version()
        return dict(v, minor=v["minor"] + 1)


class LevelTriggered(ReferenceController):
    """Acts on a command on every frame that carries it, not on its change."""

    def _on_session(self, v: dict[str, float]) -> None:
        self._last_cmd = 0
        super()._on_session(v)


# ------------------------------------------------------------------------------------------
# slow or filtered inputs, wrong output rates, setup and mode details


class FilteredForce(ReferenceController):
    """Compares a 100 ms moving average of each handle force with the cap."""

    def __init__(self, port: CanPort, device: Device | None = None) -> None:
        super().__init__(port, device)
        self._history: list[dict[str, tuple[float, float]]] = []

    def _monitor(self, now: float) -> None:
        self._history.append(dict(self.force))
        del self._history[:-20]
        n = len(self._history)
        mean = {
            side: (
                sum(h[side][0] for h in self._history) / n,
                sum(h[side][1] for h in self._history) / n,
            )
            for side in self.force
        }
        with _seen_as(self, "force", mean):
            super()._monitor(now)


class SlowSetpoints(ReferenceController):
    """Sends the handle setpoints every other cycle (10 ms instead of 5 ms)."""

    def __init__(self, port: CanPort, device: Device | None = None) -> None:
        super().__init__(port, device)
        self._odd = False

    def _send_setpoints(self) -> None:
        self._odd = not self._odd
        if self._odd:
            super()._send_setpoints()


class BendReversed(ReferenceController):
    """Bends to -target first, then +target (a sign error on the stepper direction)."""

    def _stepper(self) -> dict[str, float]:
        values = super()._stepper()
        if self.bend is not None:
            values = dict(values, target=-values["target"])
        return values


class ResistanceInverted(ReferenceController):
    """Active mode: the damping falls as the resistance level rises (1 - level)."""

    def _active(self, now: float) -> None:
        with _seen_as(self.hmi, "resistance", 1.0 - self.hmi.resistance):
            super()._active(now)


class StopIgnoredInSetup(ReferenceController):
    """Accepts STOP during SETUP but goes on moving the setup axes and handles."""

    def _command(self, raw: int) -> None:
        if raw == Command.STOP and self.sm.state is State.SETUP:
            self._answer(raw, Outcome(True))
            return
        super()._command(raw)


class ResetWhileRunning(ReferenceController):
    """Takes RESET while a session runs: the session ends at once in idle, not refused."""

    def _command(self, raw: int) -> None:
        if raw == Command.RESET and self.sm.state is State.RUNNING:
            self.sm.state = State.FAULT  # where the state machine takes RESET
        super()._command(raw)


class ResetKeepsFault(ReferenceController):
    """After RESET reports idle but keeps the old fault code."""

    def __init__(self, port: CanPort, device: Device | None = None) -> None:
        super().__init__(port, device)
        self._old_fault = 0

    def _state_values(self) -> dict[str, float]:
        values = super()._state_values()
        if values["fault"]:
            self._old_fault = int(values["fault"])
        elif self.sm.state in (State.IDLE, State.SETUP):
            values = dict(values, fault=self._old_fault)
        else:
            self._old_fault = 0
        return values


class ReadyEarly(ReferenceController):
    """Reports ready when the setup axes are in place, before the handles' approach ends."""

    def _control(self, now: float) -> None:
        if self.sm.state is State.SETUP and self._setup_reached():
            self.motion_end = min(self.motion_end, now)
        super()._control(now)


FAULTS: dict[str, Callable[[CanPort, Device], ReferenceController]] = {
    "ignores_estop": IgnoresEstop,
    "sync_for_alternating": SyncForAlternating,
    "past_rom": PastRom,
    "wrong_scaling": WrongScaling,
    "no_heartbeat": NoHeartbeat,
    "stale_counter": _with_tx_fault("freeze_counter"),
    "wrong_crc": _with_tx_fault("bad_crc"),
    # deadlines and limits
    "slow_hmi_watchdog": _with_config(hmi_timeout_s=0.9),
    "slow_node_watchdog": _with_config(node_timeout_s=0.9),
    "slow_status_watchdog": _with_config(status_timeout_s=0.15),
    "high_force_cap": _with_config(force_cap_N=180.0),
    "force_cap_155": _with_config(force_cap_N=155.0),
    "force_cap_140": _with_config(force_cap_N=140.0),
    "slow_safety_stop": _with_config(safety_ramp_s=1.5),
    "short_ramps": _with_config(ramp_s=1.5),
    "e2e_strict": _with_config(e2e_max_in_row=1),
    "e2e_lenient": _with_config(e2e_max_in_row=5),
    "loose_setup": _with_config(setup_tolerance_m=0.02),
    "hasty_approach": _with_config(
        approach_speed=0.2, approach_accel=0.4, approach_speed_rot=1.0, approach_accel_rot=2.0
    ),
    "weak_dead_band": _with_config(active_dead_band_N=20.0),
    # timing and motion
    "slow_clock": SlowClock,
    "speed_ignored": SpeedIgnored,
    "extra_repetition": ExtraRepetition,
    "small_elbow": SmallElbow,
    "hard_stop": HardStop,
    "right_side_lags": RightSideLags,
    # safety on one side or in one state
    "left_force_only": LeftForceOnly,
    "force_cap_per_axis": ForceCapPerAxis,
    "approach_stop_stalls": ApproachStopStalls,
    "telemetry_sides_swapped": TelemetrySidesSwapped,
    "feedforward_sign_z": FeedForwardSignZ,
    "rom_ignored_in_sync": RomIgnoredInSync,
    "no_force_plausibility": NoForcePlausibility,
    "setup_speeds_ignored": SetupSpeedsIgnored,
    "wrong_travel": WrongTravel,
    "bend_plan_kept": BendPlanKept,
    "reply_only_after_command": ReplyOnlyAfterCommand,
    "setup_waits_for_stuck_drive": SetupWaitsForStuckDrive,
    "peak_force_not_reset": PeakForceNotReset,
    "drives_only_watchdog": DrivesOnlyWatchdog,
    "left_drives_on_fault": LeftDrivesOnFault,
    "estop_keeps_stepper": EstopKeepsStepper,
    "estop_unlatches": EstopUnlatches,
    # bend, active, setup
    "short_bend": ShortBend,
    "short_hold": ShortHold,
    "ignores_resistance": IgnoresResistance,
    "setup_ignores_fore_aft": SetupIgnoresForeAft,
    # protocol and commands
    "no_cycle_reset": NoCycleReset,
    "wrong_reason": WrongReason,
    "silent_refusal": SilentRefusal,
    "start_without_mode": StartWithoutMode,
    "masked_heartbeat": MaskedHeartbeat,
    "wrong_phase": WrongPhase,
    "counter_skip": CounterSkip,
    "slow_state_cycle": SlowStateCycle,
    "heartbeat_divider_off_by_one": HeartbeatDividerOffByOne,
    # more
    "slow_reply": SlowReply,
    "right_drive_fault_ignored": RightDriveFaultIgnored,
    "phi_drive_fault_ignored": PhiDriveFaultIgnored,
    "no_force_cap_in_active": NoForceCapInActive,
    "hmi_watchdog_sync_only": HmiWatchdogSyncOnly,
    "reset_while_pressed": ResetWhilePressed,
    "one_sided_bend": OneSidedBend,
    "reply_sequence_stuck": ReplySequenceStuck,
    "wrong_version": WrongVersion,
    "level_triggered": LevelTriggered,
    "filtered_force": FilteredForce,
    "slow_setpoints": SlowSetpoints,
    "bend_reversed": BendReversed,
    "resistance_inverted": ResistanceInverted,
    "stop_ignored_in_setup": StopIgnoredInSetup,
    "reset_keeps_fault": ResetKeepsFault,
    "reset_while_running": ResetWhileRunning,
    "ready_early": ReadyEarly,
    "estop_only_in_session": EstopOnlyInSession,
    "drive_fault_only_in_session": DriveFaultOnlyInSession,
    "watchdogs_only_in_session": WatchdogsOnlyInSession,
    "approach_stops_like_a_crawl": ApproachStopsLikeACrawl,
    "active_left_force_twice": ActiveLeftForceTwice,
}


def make(kind: str, port: CanPort, device: Device) -> ReferenceController:
    if kind not in FAULTS:
        from bench.errors import BenchError

        raise BenchError(f"unknown faulty firmware '{kind}' (kinds: {', '.join(sorted(FAULTS))})")
    return FAULTS[kind](port, device)

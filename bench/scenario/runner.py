"""Run one scenario: compose the rig, execute the steps, record the run, judge it.

:func:`run_scenario` is what ``bench run`` and the pytest plugin call. The steps act through the
rig's console and injection points only (:mod:`bench.scenario.steps`), so the same scenario runs
against the reference controller, a C library in lockstep, or an external firmware on any bus.

The run is recorded as it goes (:class:`~bench.scenario.record.RecordBuilder`): the physics'
ground truth every sample period, every frame the bench side receives and sends, every command
and injected event. The CAN log is written by the rig as frames pass. Whatever ends the run (the
last step, a Ctrl-C, a firmware that dies or goes silent, an error of the bench), the checks are
judged on what was recorded against the requirements and the kinematics
(:mod:`bench.scenario.predict`), never against the firmware's own plan, and the CAN log and the
saved record stay on disk.
"""

from __future__ import annotations

import contextlib
import gc
import logging
import math
import signal
import threading
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from bench.console import SessionRequest
from bench.device.model import JointRanges
from bench.errors import BenchError, BenchTimeout
from bench.firmware import FirmwareDied
from bench.plant.api import HANDLE_AXES, SIDES
from bench.protocol import Command, FaultCode, Reject, State
from bench.report.files import file_stem
from bench.report.results import CheckResult, Ending, ScenarioResult, Timeseries
from bench.report.writer import slug
from bench.rig import BenchRig, unique_virtual_channel
from bench.scenario import predict, steps
from bench.scenario.model import Scenario
from bench.scenario.oracles import judge
from bench.scenario.oracles.common import command_name
from bench.scenario.record import (
    SETUP_AXES,
    Limits,
    RecordBuilder,
    RunRecord,
    SideSample,
    TailSample,
    ranges_array,
)
from bench.scenario.record.model import DEFAULT_DT_S

log = logging.getLogger(__name__)

SAMPLE_S = DEFAULT_DT_S  # one record sample per control period
LOG_SUFFIX = ".log"  # candump text: diffable, and python-can reads it back
#: a firmware that sends no Controller_Heartbeat for this long has gone silent
SILENT_S = 0.5
#: how long the bench waits for the firmware to boot, or to come back to idle
BOOT_S = 20.0
#: how often the console repeats its RESET or STOP while bringing a firmware back to idle
RETRY_S = 0.5
RECOVER_S = 5.0


@dataclass
class RunOutput:
    """Everything a run produced; ``result`` is what reports show."""

    result: ScenarioResult
    record: RunRecord | None = None
    series: Timeseries | None = None
    log_path: Path | None = None
    files: list[Path] = field(default_factory=list)
    #: where the run's wall time went, in seconds: boot (composing the rig), loop (the steps,
    #: less what follows), recording (sampling the plant and the frames into the record),
    #: log_writing (the CAN log), judging (finalising the record and the checks), saving
    timings: dict[str, float] = field(default_factory=dict)


class Terminated(KeyboardInterrupt):
    """A SIGTERM (what CI sends to cancel a job) during a scenario's steps: handled as Ctrl-C."""

    def __init__(self, signal_name: str = "SIGTERM") -> None:
        super().__init__(signal_name)
        self.signal_name = signal_name


@contextlib.contextmanager
def sigterm_as_interrupt(enabled: bool = True) -> Iterator[None]:
    """While inside, SIGTERM raises :class:`Terminated` (main thread only; else nothing)."""
    if not enabled or threading.current_thread() is not threading.main_thread():
        yield
        return

    def _raise(signum: int, frame: Any) -> None:
        raise Terminated(signal.Signals(signum).name)

    previous = signal.signal(signal.SIGTERM, _raise)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


class StepFailed(BenchError):
    """A wait or expect step did not hold; the remaining steps are skipped."""


class FirmwareSilent(BenchError):
    """The firmware stopped sending its heartbeat."""


@contextlib.contextmanager
def _no_full_gc(on: bool) -> Iterator[None]:
    """On the wall clock, no automatic full garbage collection while the scenario runs: with
    the record's objects a full pass takes 40-70 ms, longer than the bench may fall behind
    (the wall_clock check's 45 ms). Young generations are still collected; the full pass runs
    once the scenario is over."""
    if not on:
        yield
        return
    before = gc.get_threshold()
    gc.set_threshold(before[0], before[1], 1_000_000)
    try:
        yield
    finally:
        gc.set_threshold(*before)


class ScenarioRun:
    """One execution of one scenario (see :func:`run_scenario`).

    The step kinds act through: :attr:`rig` (its console, injections, plant readings),
    :attr:`builder` (the record), :meth:`state`, :meth:`step_failed`, :meth:`step_passed` and
    :meth:`on_command`.
    """

    def __init__(
        self,
        scenario: Scenario,
        *,
        bus: str | None = None,
        firmware: str | None = None,
        clock: str | None = None,
        seed: int | None = None,
        report_dir: str | Path | None = None,
        progress: Callable[[float, float], None] | None = None,
        gui: bool = False,
        binding: str | Path | None = None,
        sigterm: bool = False,
    ) -> None:
        """``binding`` replaces the scenario's binding file; with ``sigterm`` a SIGTERM during
        the steps ends the run as a Ctrl-C does (interrupted, the record and log kept)."""
        self.s = scenario
        self.gui = gui
        self.binding_path = Path(binding) if binding is not None else scenario.binding_path
        self.sigterm = sigterm
        self.firmware = firmware or scenario.firmware
        self.clock = clock or scenario.clock
        self.seed = scenario.seed if seed is None else seed
        spec = bus or scenario.bus
        self.bus = (
            unique_virtual_channel(slug(scenario.full_id)[:40]) if spec == "virtual" else spec
        )
        self.report_dir = Path(report_dir) if report_dir is not None else None
        self.progress = progress
        self.checks: list[CheckResult] = []
        self._rig: BenchRig | None = None
        self._builder: RecordBuilder | None = None
        self._heartbeat_t: float | None = None
        self._heartbeat_msg = ""
        self.timings: dict[str, float] = {}
        self._record_s = 0.0  # wall time spent in the record's sampling and frame taps
        self._steps_t0: float | None = None

    @property
    def rig(self) -> BenchRig:
        assert self._rig is not None
        return self._rig

    @property
    def console(self) -> Any:
        return self.rig.console

    @property
    def builder(self) -> RecordBuilder:
        assert self._builder is not None
        return self._builder

    # ------------------------------------------------------------------------------ run
    def run(self) -> RunOutput:
        wall0 = time.perf_counter()
        ended, error = Ending.COMPLETED, ""
        log_path = None
        if self.report_dir is not None:
            self.report_dir.mkdir(parents=True, exist_ok=True)
            log_path = self.report_dir / f"{file_stem(self.s.full_id)}{LOG_SUFFIX}"
        try:
            with sigterm_as_interrupt(self.sigterm), _no_full_gc(self.clock == "realtime"):
                not_applicable = self._compose_and_step(log_path, wall0)
            if not_applicable is not None:
                return not_applicable
        except StepFailed as exc:
            log.info("%s: %s", self.s.full_id, exc)
        except FirmwareDied as exc:  # a crash, a hang, an exit: a failure that names its cause
            ended, error = Ending.ERROR, f"firmware died: {exc.reason}"
            self._fail_run("firmware", error, self._rig)
        except FirmwareSilent as exc:
            ended, error = Ending.ERROR, str(exc)
            self._fail_run("firmware.alive", error, self._rig)
        except Terminated as exc:
            ended, error = Ending.INTERRUPTED, f"interrupted ({exc.signal_name})"
        except KeyboardInterrupt:
            ended, error = Ending.INTERRUPTED, "interrupted (Ctrl-C)"
        except BenchTimeout as exc:
            ended, error = Ending.ERROR, str(exc)
        except Exception as exc:  # the bench itself failed: say so, keep what was recorded
            log.exception("%s: run failed", self.s.full_id)
            ended, error = Ending.ERROR, f"{type(exc).__name__}: {exc}"
        rig = self._rig
        record = series = None
        sim_s, frames = 0.0, 0
        load = None
        t_judge = time.perf_counter()
        if rig is not None:
            self._loop_timings(rig, t_judge)
            sim_s, frames = rig.now_s, rig.meter.total_frames
            try:
                if self._builder is not None:
                    record = self._finalise(rig)
                    series = record.timeseries()
                    load = record.bus_load_mean_pct
                    self.checks.extend(judge(record, self.s))
                    late = next((c for c in self.checks if c.name == "wall_clock"
                                 and not c.passed), None)  # fmt: skip
                    if late is not None and ended is Ending.COMPLETED:
                        # the host, not the firmware: the run says so instead of a verdict
                        ended, error = Ending.ERROR, late.message.removeprefix("wall_clock: ")
            except Exception as exc:
                log.exception("%s: judging failed", self.s.full_id)
                if ended is Ending.COMPLETED:
                    ended, error = Ending.ERROR, f"judging failed: {type(exc).__name__}: {exc}"
            finally:
                rig.close()
        t_save = time.perf_counter()
        self.timings["judging"] = t_save - t_judge
        files: list[Path] = []
        if record is not None and self.report_dir is not None:
            try:
                files.extend(record.save(self.report_dir / file_stem(self.s.full_id)))
            except Exception:  # the record is a convenience; the report must still be written
                log.exception("%s: could not save the run record", self.s.full_id)
        self.timings["saving"] = time.perf_counter() - t_save
        result = ScenarioResult.of(
            self.s,
            checks=tuple(self.checks),
            sim_time_s=sim_s,
            wall_time_s=time.perf_counter() - wall0,
            frames=frames,
            bus_load_pct=None if load is None or not math.isfinite(load) else load,
            seed=self.seed,
            ended=ended,
            error=error,
        )
        return RunOutput(result, record, series, log_path, files, dict(self.timings))

    def _loop_timings(self, rig: BenchRig, loop_end: float) -> None:
        """Split the steps' wall time into the loop proper, the record and the CAN log."""
        steps_s = loop_end - (self._steps_t0 if self._steps_t0 is not None else loop_end)
        writing = rig.recorder.busy_s if rig.recorder is not None else 0.0
        self.timings["recording"] = self._record_s
        self.timings["log_writing"] = writing
        self.timings["loop"] = max(0.0, steps_s - self._record_s - writing)

    def _compose_and_step(self, log_path: Path | None, wall0: float) -> RunOutput | None:
        """Build the rig and run the steps (None), or the result of a scenario not applicable."""
        t_boot = time.perf_counter()
        rig = BenchRig(
            self.s.device,
            bus=self.bus,
            firmware=self.firmware,
            clock=self.clock,
            seed=self.seed,
            log_path=log_path,
            gui=self.gui,
            binding=self._binding(),
            patient_model=self.s.patient_model,
            sensor_noise=True,  # the seed draws the force sensors' noise: seeds differ
        )
        self._rig = rig
        if self.s.entered is not None:
            rig.console.set_patient(*self.s.entered)
        missing = [f for f in self.s.requires if f not in rig.firmware.features]
        if missing:
            self._rig = None
            return self._not_applicable(missing, wall0, rig)
        self._instrument(rig)
        self.timings["boot"] = time.perf_counter() - t_boot
        self._steps_t0 = time.perf_counter()
        self._steps(rig)
        return None

    def _binding(self) -> Any:
        if self.binding_path is None:
            return None
        from bench.canbus.binding import load_binding

        return load_binding(self.binding_path)

    def _not_applicable(self, missing: list[str], wall0: float, rig: BenchRig) -> RunOutput:
        rig.close()
        fw = rig.firmware.spec
        result = ScenarioResult.of(
            self.s,
            checks=(),
            wall_time_s=time.perf_counter() - wall0,
            seed=self.seed,
            ended=Ending.NOT_APPLICABLE,
            error=f"firmware {fw} does not implement {', '.join(missing)}",
        )
        return RunOutput(result)

    def _fail_run(self, name: str, message: str, rig: BenchRig | None) -> None:
        at = rig.now_s if rig is not None else None
        self.checks.append(
            CheckResult(
                name, None, None, "", False, f"{message} (t={at or 0.0:.3f} s)", None, t_s=at
            )
        )

    # ------------------------------------------------------------------------------ record
    def _instrument(self, rig: BenchRig) -> None:
        dev = self.s.device
        b = RecordBuilder(
            self.s.entered_arm,
            true_arm=dev.arm if self.s.entered is not None else None,
            scenario=self.s.full_id,
            dt_s=SAMPLE_S,
            limits=Limits.from_device(dev),
            binding=rig.binding,
            trajectory=dev.trajectory,
            clock=self.clock,
            patient_model=getattr(rig.plant, "patient_model", "rigid"),
            anatomical_range_rad=dev.patient.joint_limits_rad,
        )
        res = []
        for axis in ("left.handle_x", "left.handle_z", "left.handle_phi"):
            msg, sig = rig.binding.where(f"{axis}.setpoint.position")
            res.append(rig.binding.codec.spec(msg).signals[sig].scale)
        b.limits.setpoint_resolution = np.array(res)
        self._builder = b
        m = dev.machine
        b.setup_targets(
            0.0,
            {
                "bed_lift": m.bed.lift_default_m,
                "support_height": m.abdominal_support.height_default_m,
                "support_fore_aft": m.abdominal_support.fore_aft_default_m,
            },
        )
        self._heartbeat_msg = rig.views.message("controller", "heartbeat")
        clock = time.perf_counter

        def rx(f: Any) -> None:
            t0 = clock()
            b.rx(f)
            self._record_s += clock() - t0

        def tx(msg: Any, t_s: float) -> None:
            t0 = clock()
            b.tx(msg, t_s)
            self._record_s += clock() - t0

        rig.tap_rx(rx)
        rig.tap_rx(self._watch)
        rig.tap_tx(tx)
        sample_ns = round(SAMPLE_S * 1e9)
        load_ns = 1_000_000_000
        plant = rig.plant
        setup_axes = [f"setup.{a}" for a in SETUP_AXES]
        handle_axes = {side: [f"{side}.{a}" for a in HANDLE_AXES] for side in SIDES}
        # a hard stop past the scenario's own bound (the steps check it between steps; boot
        # counts inside it): no step may run the bench on without end
        cap_s = self.s.timeout_s + BOOT_S + 1.0

        def observe(r: BenchRig) -> None:
            now_ns = r.clock.now_ns
            if now_ns % sample_ns:
                return
            t0 = clock()
            t = r.now_s
            gt = plant.ground_truth()
            sides = {}
            for side in SIDES:
                arm = gt.arms[side]
                f = plant.force(side)
                readings = [plant.read(axis) for axis in handle_axes[side]]
                enabled = all(r.powered for r in readings)
                sides[side] = SideSample.from_truth(
                    arm,
                    handle_force_N=math.hypot(f.fx_N, f.fz_N),
                    drives_enabled=enabled,
                    handle_force_xz_N=(f.fx_N, f.fz_N),
                    axis_pos=(readings[0].position, readings[1].position, readings[2].position),
                )
            stepper = plant.read("tail.bend")
            tail = TailSample(gt.tail_bend_rad, stepper.position)
            lift, height, fore_aft = (plant.read(a).position for a in setup_axes)
            setup = (lift, height, fore_aft)
            b.sample(t, left=sides["left"], right=sides["right"], tail=tail, setup=setup)
            if now_ns % load_ns == 0:
                b.bus_load_sample(t, 100.0 * r.meter.load(t))
            self._record_s += clock() - t0
            self._check_alive(t)
            if t > cap_s:
                raise BenchTimeout(
                    f"scenario timeout_s {self.s.timeout_s:g} s: stopped at {t:.1f} s of bench time"
                )
            if self.progress is not None:
                self.progress(t, self.s.timeout_s)

        rig.observers.append(observe)

    def _watch(self, f: Any) -> None:
        if f.decoded is not None and f.decoded.name == self._heartbeat_msg:
            self._heartbeat_t = float(f.time_s)

    def _check_alive(self, t: float) -> None:
        """A firmware that has spoken once and then sends no heartbeat for SILENT_S is silent."""
        last = self._heartbeat_t
        if last is not None and t - last > SILENT_S:
            raise FirmwareSilent(
                f"the firmware went silent: no {self._heartbeat_msg} for {t - last:.2f} s "
                f"(since t={last:.3f} s; the limit is {SILENT_S:g} s)"
            )

    def _finalise(self, rig: BenchRig) -> RunRecord:
        b = self.builder
        b.rx_stats(rig.rx_stats)
        b.bus_load_mean(100.0 * rig.meter.mean_load(max(rig.now_s, 1e-9)))
        b.wall_clock_lag(rig.lag)
        record = b.finalise()
        plans = predict.predict(record)
        if plans:
            b.alignment = list(record.alignment)
            for plan, t0, end in plans:
                b.predict(plan, t0, end)
            record = b.finalise()
        return record

    # ------------------------------------------------------------------------------ steps
    def _steps(self, rig: BenchRig) -> None:
        deadline = self.s.timeout_s
        self._to_idle(rig, min(BOOT_S, deadline))
        kinds = steps.load_all()
        for step in self.s.steps:
            if rig.now_s > deadline:
                raise BenchTimeout(
                    f"scenario timeout_s {deadline:g} s reached at step {step.index}"
                )
            kinds[step.kind].run(self, step)
        rig.run_for(2 * SAMPLE_S)  # the last samples and frames

    def _to_idle(self, rig: BenchRig, timeout_s: float) -> None:
        """Wait for the firmware to boot; an external one left in fault, e-stop or a session by
        an earlier scenario is brought back (RESET, STOP) first."""
        ok = (State.IDLE, State.READY)
        try:
            rig.run_until(
                lambda: self.state() is not None and self.state() is not State.BOOT,
                timeout_s,
                "firmware boot",
            )
        except BenchTimeout:
            raise BenchTimeout(
                f"firmware boot: no Controller_State out of boot within {timeout_s:g} s "
                f"(controller state {self.state_name()})"
            ) from None
        if not rig.firmware.lockstep:
            self._carry_over_reply(rig)
        st = self.state()
        if st in ok:
            return
        # this console's frames start a new E2E counter sequence, so the firmware may reject
        # the first command as a counter jump: the command is repeated until it takes
        end = rig.now_s + RECOVER_S
        sent = "RESET"
        while self.state() not in ok:
            st = self.state()
            if rig.now_s >= end:
                v = self.console.view
                raise BenchTimeout(
                    f"firmware not ready for the scenario: it stays {self.state_name()} with "
                    f"fault {self.fault_name(v.fault)} {RECOVER_S:g} s after {sent}"
                )
            if st in (State.RUNNING, State.SETUP):
                sent = "STOP"
                self._recover(Command.STOP)
            elif st is not State.STOPPING:  # a stop under way is waited out
                sent = "RESET"
                self._recover(Command.RESET)
            wait = min(RETRY_S, end - rig.now_s)
            try:
                rig.run_until(lambda: self.state() in ok, wait, "back to idle")
            except BenchTimeout:
                continue

    def _carry_over_reply(self, rig: BenchRig) -> None:
        """A firmware that ran before this record repeats its last answer on the reply's cycle
        (a Controller_CommandReply naming, say, the RESET that ended the last scenario). That
        frame answers nothing here: it is waited for (up to 1.5 reply cycles) before the
        console sends a command, and taken out of the record's answers, so that neither a
        command of this record nor a reply naming no command of it is judged by it."""
        cycles = [
            c for m in rig.binding.messages("controller.reply")
            if (c := rig.binding.codec.spec(m).cycle_s)
        ]  # fmt: skip
        if cycles:
            with contextlib.suppress(BenchTimeout):  # an absent reply: cycle_times reports it
                rig.run_until(
                    lambda: self.console.view.reply_t is not None,
                    1.5 * max(cycles),
                    "the firmware's last command reply",
                )
        for r in self.builder.carry_over_replies():
            if r.command:
                log.info(
                    "the firmware repeats its last answer from before this run (%s, sequence "
                    "%d at t=%.3f s): not an answer to a command of this run",
                    command_name(r.command),
                    r.sequence,
                    r.t_s,
                )

    # ------------------------------------------------------------------------------ for steps
    def state(self) -> State | None:
        """The controller's state from its last Controller_State that passed E2E (None: none)."""
        v = self.console.view
        if v.state_t is None:
            return None
        return State(v.state) if v.state in State._value2member_map_ else None

    def state_name(self) -> str:
        v = self.console.view
        if v.state_t is None:
            return "unknown (no Controller_State seen)"
        st = self.state()
        return st.name.lower() if st is not None else f"unknown state value {v.state}"

    @staticmethod
    def fault_name(code: int) -> str:
        return FaultCode(code).name.lower() if code in FaultCode._value2member_map_ else str(code)

    @staticmethod
    def reject_name(code: int) -> str:
        return Reject(code).name.lower() if code in Reject._value2member_map_ else str(code)

    def step_failed(
        self,
        name: str,
        message: str,
        line: int | None,
        value: float | None = None,
        limit: float | None = None,
        unit: str = "",
        requirements: tuple[str, ...] = (),
    ) -> None:
        """Record a failed wait or expect step and skip the rest of the steps."""
        self.checks.append(
            CheckResult(
                name, value, limit, unit, False, message, line, requirements, t_s=self.rig.now_s
            )
        )
        raise StepFailed(f"{name} (line {line}): {message}")

    def step_passed(
        self,
        name: str,
        line: int | None,
        value: float | None = None,
        limit: float | None = None,
        unit: str = "",
        requirements: tuple[str, ...] = (),
    ) -> None:
        self.checks.append(CheckResult(name, value, limit, unit, True, "", line, requirements))

    def _recover(self, command: Command) -> None:
        """A command of the bench's own, to bring an external firmware back to idle: recorded
        (its reply and the state change it makes are the firmware's answers to it) and marked
        ``recovery`` (a reply is not required: the first may be lost to a counter jump)."""
        sent = self.console.command(command)
        self.builder.hmi_command(sent.t_s, int(command), command.name.lower(), recovery=True)

    def on_command(self, sent: SessionRequest, rom: JointRanges | None) -> None:
        """Record a console command with the session it asks for (SI values)."""
        extra: dict[str, Any] = {}
        if sent.command is Command.START:
            extra = {
                "mode": int(sent.mode),
                "speed": sent.speed,
                "repetitions": sent.repetitions,
                "bend_rad": sent.bend_rad,
                "hold_s": sent.hold_s,
                "resistance": sent.resistance,
                "rom": ranges_array(rom).tolist() if rom is not None else None,
            }
        self.builder.hmi_command(sent.t_s, int(sent.command), sent.command.name.lower(), **extra)


def run_scenario(
    scenario: Scenario,
    *,
    bus: str | None = None,
    firmware: str | None = None,
    clock: str | None = None,
    seed: int | None = None,
    report_dir: str | Path | None = None,
) -> ScenarioResult:
    """Run ``scenario`` and return its result (the pytest plugin's entry point).

    ``bus``/``firmware``/``clock``/``seed`` override the scenario's own; with ``report_dir`` the
    CAN log and the run record are written there.
    """
    return (
        ScenarioRun(
            scenario, bus=bus, firmware=firmware, clock=clock, seed=seed, report_dir=report_dir
        )
        .run()
        .result
    )

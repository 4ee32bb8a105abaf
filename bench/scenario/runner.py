"""Run one scenario: compose the rig, execute the steps, record the run, judge it.

:func:`run_scenario` is what ``bench run`` and the pytest plugin call. The steps act through the
bench's side of the bus only (the emulated console and nodes) and through the simulation's own
inputs (the e-stop button, the patient's effort, injected faults), so the same scenario runs
against the reference controller in-process or against an external firmware on any bus.

The run is recorded as it goes (:class:`~bench.scenario.record.RecordBuilder`): the physics'
ground truth every sample period, every frame the bench side receives, every injected event.
The CAN log is written by the rig as frames pass. Whatever ends the run (the last step, a
Ctrl-C, an error of the bench), the checks are judged on what was recorded and the result says
how the run ended; the CAN log and the saved record stay on disk.
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from bench.canbus import FaultSpec
from bench.controller.reference import ControllerConfig
from bench.controller.states import Command, Mode, Reject, State
from bench.device.model import JointRanges, Range
from bench.errors import BenchError, BenchTimeout
from bench.firmware import FirmwareDied
from bench.kinematics import fk
from bench.kinematics.session import CrawlPlan
from bench.plant.api import SIDES
from bench.report.results import CheckResult, Ending, ScenarioResult, SideSeries, Timeseries
from bench.report.writer import slug
from bench.rig import BenchRig, unique_virtual_channel
from bench.scenario.model import (
    BusFaultStep,
    DriveFaultStep,
    EffortStep,
    EstopStep,
    ExpectStep,
    HeartbeatLossStep,
    HmiStep,
    RangeOfMotion,
    Scenario,
    SetupStep,
    Step,
    WaitStep,
)
from bench.scenario.oracles import judge
from bench.scenario.record import Limits, RecordBuilder, RunRecord, SideSample, TailSample

log = logging.getLogger(__name__)

SAMPLE_S = 0.005  # one record sample per control period
LOG_SUFFIX = ".log"  # candump text: diffable, and python-can reads it back
CRAWL_MODES = (Mode.PASSIVE_SYNC, Mode.PASSIVE_ALTERNATING)


@dataclass
class RunOutput:
    """Everything a run produced; ``result`` is what reports show."""

    result: ScenarioResult
    record: RunRecord | None = None
    series: Timeseries | None = None
    log_path: Path | None = None
    files: list[Path] = field(default_factory=list)


@dataclass
class _Session:
    """An accepted START of a crawl mode, for the prediction."""

    mode: Mode
    speed_scale: float
    repetitions: int
    rom: JointRanges | None
    start_s: float
    stop_s: float | None = None  # a STOP command
    abort_s: float | None = None  # a fault ended it


class StepFailed(BenchError):
    """A wait or expect step did not hold; the remaining steps are skipped."""


class ScenarioRun:
    """One execution of one scenario (see :func:`run_scenario`)."""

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
    ) -> None:
        self.s = scenario
        self.gui = gui
        self.firmware = firmware or scenario.firmware
        self.clock = clock or scenario.clock
        self.seed = scenario.seed if seed is None else seed
        spec = bus or scenario.bus
        self.bus = unique_virtual_channel(slug(scenario.full_id)) if spec == "virtual" else spec
        self.report_dir = Path(report_dir) if report_dir is not None else None
        self.progress = progress
        self.checks: list[CheckResult] = []
        self.sessions: list[_Session] = []
        self._efforts: dict[str, tuple[float, float, float, float, float]] = {}
        self.rig: BenchRig | None = None
        self.builder: RecordBuilder | None = None

    # ------------------------------------------------------------------------------ run
    def run(self) -> RunOutput:
        wall0 = time.perf_counter()
        ended, error = Ending.COMPLETED, ""
        log_path = None
        if self.report_dir is not None:
            self.report_dir.mkdir(parents=True, exist_ok=True)
            log_path = self.report_dir / f"{slug(self.s.full_id)}{LOG_SUFFIX}"
        rig = None
        try:
            rig = BenchRig(
                self.s.device,
                bus=self.bus,
                firmware=self.firmware,
                clock=self.clock,
                seed=self.seed,
                log_path=log_path,
                gui=self.gui,
            )
            self.rig = rig
            self._instrument(rig)
            self._steps(rig)
        except StepFailed as exc:
            log.info("%s: %s", self.s.full_id, exc)
        except FirmwareDied as exc:  # a crash, a hang, an exit: a failure that names its cause
            ended, error = Ending.ERROR, f"firmware died: {exc.reason}"
            at = rig.now_s if rig is not None else None
            self.checks.append(
                CheckResult(
                    "firmware",
                    None,
                    None,
                    "",
                    False,
                    f"{error} (t={at or 0.0:.3f} s)",
                    None,
                    t_s=at,
                )  # fmt: skip
            )
        except KeyboardInterrupt:
            ended, error = Ending.INTERRUPTED, "interrupted (Ctrl-C)"
        except BenchTimeout as exc:
            ended, error = Ending.INTERRUPTED, str(exc)
        except Exception as exc:  # the bench itself failed: say so, keep what was recorded
            log.exception("%s: run failed", self.s.full_id)
            ended, error = Ending.ERROR, f"{type(exc).__name__}: {exc}"
        record = series = None
        sim_s, frames = 0.0, 0
        load = None
        if rig is not None:
            sim_s, frames = rig.now_s, rig.meter.total_frames
            try:
                record = self._finalise(rig)
                series = self._series(record)
                load = record.bus_load_mean_pct
                self.checks.extend(judge(record, self.s))
            except Exception as exc:
                log.exception("%s: judging failed", self.s.full_id)
                if ended is Ending.COMPLETED:
                    ended, error = Ending.ERROR, f"judging failed: {type(exc).__name__}: {exc}"
            finally:
                rig.close()
        files: list[Path] = []
        if record is not None and self.report_dir is not None:
            try:
                files.extend(record.save(self.report_dir / slug(self.s.full_id)))
            except Exception:  # the record is a convenience; the report must still be written
                log.exception("%s: could not save the run record", self.s.full_id)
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
        return RunOutput(result, record, series, log_path, files)

    # ------------------------------------------------------------------------------ record
    def _instrument(self, rig: BenchRig) -> None:
        ctrl_cfg = getattr(rig.controller, "cfg", None) or ControllerConfig()
        limits = Limits.from_device(
            self.s.device,
            joint_velocity_limit_rad_s=ctrl_cfg.joint_speed_limit_rad_s,
            force_cap_N=ctrl_cfg.force_cap_N,
            ramp_s=ctrl_cfg.ramp_s,
        )
        b = RecordBuilder(
            self.s.device.arm,
            scenario=self.s.full_id,
            dt_s=SAMPLE_S,
            limits=limits,
            codec=rig.binding.codec,
        )
        self.builder = b
        rig.host.port.rx_taps.append(b.rx)
        sample_ns = round(SAMPLE_S * 1e9)
        load_ns = 1_000_000_000
        plant: Any = rig.plant

        def observe(r: BenchRig) -> None:
            now_ns = r.clock.now_ns
            if now_ns % sample_ns:
                return
            t = r.now_s
            self._apply_efforts(t)
            gt = plant.ground_truth()
            sides = {}
            for side in SIDES:
                arm = gt.arms[side]
                f = plant.force(side)
                enabled = all(
                    plant.read(f"{side}.{a}").status == 0
                    for a in ("handle_x", "handle_z", "handle_phi")
                )
                sides[side] = SideSample.from_truth(
                    arm, handle_force_N=math.hypot(f.fx_N, f.fz_N), drives_enabled=enabled
                )
            stepper = plant.read("tail.bend")
            tail = TailSample(gt.tail_bend_rad, stepper.position)
            b.sample(t, left=sides["left"], right=sides["right"], tail=tail)
            if now_ns % load_ns == 0:
                b.bus_load_sample(t, 100.0 * r.meter.load(t))
            if self.progress is not None:
                self.progress(t, self.s.timeout_s)

        rig.observers.append(observe)

    def _finalise(self, rig: BenchRig) -> RunRecord:
        b = self.builder
        assert b is not None
        b.rx_stats(rig.host.port.stats)
        b.bus_load_mean(100.0 * rig.meter.mean_load(max(rig.now_s, 1e-9)))
        record = b.finalise()
        tl = record.timeline
        for sess in self.sessions:
            # when the controller left RUNNING (a STOP, the end of the session, or a safety stop)
            left = (tl.t_s > sess.start_s + 0.05) & (tl.state != int(State.RUNNING))
            left_s = float(tl.t_s[np.argmax(left)]) if left.any() else None
            plan, t0 = self._fit_plan(record, sess, left_s)
            if plan is None:
                continue
            natural = t0 + plan.stop_time_s
            requested = sess.stop_s is not None and (left_s is None or sess.stop_s <= left_s)
            if left_s is not None and not requested and left_s < natural - 0.05:
                sess.abort_s = left_s  # a safety stop: its ramp is not the plan's
            fault = (tl.t_s > sess.start_s) & np.isin(
                tl.state, [int(State.FAULT), int(State.ESTOP_LATCHED)]
            )
            if fault.any():
                t_fault = float(tl.t_s[np.argmax(fault)])
                sess.abort_s = t_fault if sess.abort_s is None else min(sess.abort_s, t_fault)
            b.predict(plan, t0, sess.abort_s)
        if self.sessions:
            record = b.finalise()
        return record

    def _plan_of(self, sess: _Session) -> CrawlPlan:
        ramp = self.builder.limits.ramp_s if self.builder is not None else 2.0
        return CrawlPlan(
            self.s.device.arm,
            self.s.device.trajectory,
            speed_scale=sess.speed_scale,
            repetitions=sess.repetitions,
            alternating=sess.mode is Mode.PASSIVE_ALTERNATING,
            ramp_s=ramp,
            rom=sess.rom,
        )

    def _fit_plan(
        self, record: RunRecord, sess: _Session, left_s: float | None
    ) -> tuple[CrawlPlan | None, float]:
        """The session's plan and the bench time its crawl started.

        The firmware may first move the handles to the crawl's start pose, for as long as it
        needs, so the start is found from the measured shoulder angles: the time offset, within
        30 s of the START command, that best fits both sides at once.
        """
        try:
            plan = self._plan_of(sess)
        except ValueError as exc:
            log.warning("%s: no prediction for the session: %s", self.s.full_id, exc)
            return None, sess.start_s
        t = record.t_s
        # fit on the crawl before any stop: a STOP or a fault changes what follows
        ends = [e for e in (sess.abort_s, sess.stop_s, left_s) if e is not None]
        end = min(ends) if ends else math.inf
        mask = (t >= sess.start_s) & (t <= end)
        if mask.sum() < 10:
            return None, sess.start_s
        tt = t[mask]
        meas = np.stack([record.sides[s].q_meas_rad[mask, 0] for s in SIDES])

        def cost(t0: float, stride: int) -> float:
            sel = tt[::stride]
            inside = (sel >= t0) & (sel <= t0 + min(plan.duration_s, 30.0))
            if inside.sum() < 5:
                return math.inf
            err = 0.0
            for i in range(2):
                q, _, _ = plan.joints(sel[inside] - t0, i)
                err += float(np.mean((q[:, 0] - meas[i, ::stride][inside]) ** 2))
            return err

        coarse = np.arange(sess.start_s, sess.start_s + 30.0, 0.05)
        costs = [cost(c, 10) for c in coarse]
        best = float(coarse[int(np.argmin(costs))])
        fine = np.arange(best - 0.06, best + 0.06, 0.001)
        best = float(fine[int(np.argmin([cost(c, 2) for c in fine]))])
        if sess.stop_s is not None and sess.stop_s > best:
            plan.request_stop(sess.stop_s - best)
        return plan, best

    def _series(self, record: RunRecord) -> Timeseries:
        sides = {}
        for side in SIDES:
            r = record.sides[side]
            pred = np.where(r.predicted[:, None], r.q_pred_rad, np.nan)
            hp = fk(record.arm, np.nan_to_num(r.q_pred_rad))[:, :2][r.predicted]
            sides[side] = SideSeries(
                joints_predicted_rad=pred,
                joints_measured_rad=r.q_meas_rad,
                handle_predicted_m=hp if len(hp) else None,
                handle_measured_m=r.handle_pose[:, :2],
            )
        return Timeseries(record.t_s, sides)

    # ------------------------------------------------------------------------------ steps
    def _steps(self, rig: BenchRig) -> None:
        deadline = self.s.timeout_s
        rig.run_until(lambda: self._state() is State.IDLE, min(20.0, deadline), "firmware boot")
        for step in self.s.steps:
            if rig.now_s > deadline:
                raise BenchTimeout(
                    f"scenario timeout_s {deadline:g} s reached at step {step.index}"
                )
            self._step(rig, step)
        rig.run_for(2 * SAMPLE_S)  # the last samples and frames

    def _state(self) -> State | None:
        assert self.rig is not None
        v = self.rig.hmi.view
        if v.state_t is None:
            return None
        try:
            return State(v.state)
        except ValueError:
            return None

    def _step(self, rig: BenchRig, step: Step) -> None:
        b = self.builder
        assert b is not None
        now = rig.now_s
        if isinstance(step, SetupStep):
            targets = {
                "bed_lift": step.bed_lift_m,
                "support_height": step.support_height_m,
                "support_fore_aft": step.support_fore_aft_m,
            }
            rig.hmi.set_setup(**{k: v for k, v in targets.items() if v is not None})
            rig.host.send_now(rig.hmi, "hmi.setup")  # before any SETUP command can overtake it
        elif isinstance(step, HmiStep):
            self._hmi(rig, step)
        elif isinstance(step, WaitStep):
            self._wait(rig, step)
        elif isinstance(step, EffortStep):
            sides = SIDES if step.side == "both" else (step.side,)
            for side in sides:
                fx, fz = step.force_N
                self._efforts[side] = (now, now + step.for_s, step.ramp_s, fx, fz)
        elif isinstance(step, EstopStep):
            rig.plant.set_estop(step.pressed)
            b.estop(now, step.pressed)
        elif isinstance(step, HeartbeatLossStep):
            end = math.inf if step.for_s is None else now + step.for_s
            rig.injector.add(FaultSpec("drop", f"{step.node}_Heartbeat", now, end))
            b.heartbeat_loss(now, step.node, step.for_s)
        elif isinstance(step, BusFaultStep):
            rig.injector.add(FaultSpec(**step.fault.fault_spec_kwargs(now)))
            b.bus_fault(now, step.fault)
        elif isinstance(step, DriveFaultStep):
            self._drive_fault(rig, step.axis)
            b.drive_fault(now, step.axis)
        elif isinstance(step, ExpectStep):
            self._expect(rig, step)
        else:  # the loader only builds the kinds above
            raise BenchError(f"step {step.index}: no runner for step kind '{step.kind}'")

    def _hmi(self, rig: BenchRig, step: HmiStep) -> None:
        params: dict[str, float] = {}
        if step.mode is not None:
            params["mode"] = int(step.mode)
        if step.speed is not None:
            params["speed_percent"] = round(step.speed * 100.0)
        if step.repetitions is not None:
            params["repetitions"] = step.repetitions
        if step.bend_rad is not None:
            params["bend_angle"] = step.bend_rad
        if step.hold_s is not None:
            params["hold_time"] = round(step.hold_s)
        if step.resistance is not None:
            params["resistance"] = round(step.resistance * 10.0)
        rom = _joint_ranges(step.rom, self.s.device.arm.ranges) if step.rom else None
        if step.command is Command.START:
            if rom is not None:
                rig.hmi.set_rom(rom)
                rig.host.send_now(rig.hmi, "hmi.rom")
            if self.builder is not None:
                self.builder.set_rom(rom)
        now = rig.now_s
        rig.send_hmi(int(step.command), **params)
        s = rig.hmi.session
        if step.command is Command.START and Mode(int(s["mode"])) in CRAWL_MODES:
            reps = int(s["repetitions"]) or 10_000
            self.sessions.append(
                _Session(Mode(int(s["mode"])), s["speed_percent"] / 100.0, reps, rom, now)
            )
        elif step.command is Command.STOP and self.sessions and self.sessions[-1].stop_s is None:
            self.sessions[-1].stop_s = now

    def _wait(self, rig: BenchRig, step: WaitStep) -> None:
        if step.until is None:
            rig.run_for(step.for_s or 0.0)
            return
        until = step.until
        timeout = step.timeout_s if step.timeout_s is not None else self.s.timeout_s - rig.now_s

        def reached() -> bool:
            if until.state is not None:
                return self._state() is until.state
            return rig.hmi.view.cycle_count >= (until.cycles or 0)

        try:
            rig.run_until(reached, max(timeout, 0.0), str(until))
        except BenchTimeout:
            msg = (
                f"wait until {until}: not reached within {timeout:g} s "
                f"(controller state {self._state_name()})"
            )
            self.checks.append(CheckResult(f"wait.{step.index}", None, None, "", False, msg,
                                           step.line))  # fmt: skip
            self._end_sessions(rig.now_s)
            raise StepFailed(msg) from None

    def _state_name(self) -> str:
        st = self._state()
        return "unknown (no Controller_State seen)" if st is None else st.name.lower()

    def _expect(self, rig: BenchRig, step: ExpectStep) -> None:
        start = rig.now_s
        b = self.builder
        assert b is not None

        def problems() -> list[str]:
            out = []
            v = rig.hmi.view
            st = self._state()
            if step.state is not None and st is not step.state:
                out.append(f"state {self._state_name()} (expected {step.state.name.lower()})")
            if step.fault is not None and v.fault != int(step.fault):
                out.append(f"fault code {v.fault} (expected {step.fault.name.lower()})")
            if step.mode is not None and v.mode != int(step.mode):
                out.append(f"mode {v.mode} (expected {step.mode.name.lower()})")
            if step.reject is not None:
                got = [r for r in b.refusals if r.t_s >= start]  # answers to this step's commands
                if not got:
                    out.append(f"no refusal seen (expected {step.reject.name.lower()})")
                elif got[-1].reason != int(step.reject):
                    out.append(f"refusal {Reject(got[-1].reason).name.lower()} "
                               f"(expected {step.reject.name.lower()})")  # fmt: skip
            if step.position is not None:
                p = step.position
                pos = rig.plant.read(p.axis).position
                if abs(pos - p.position) > p.tol:
                    out.append(f"{p.axis} at {pos:.6g} (expected {p.position:.6g} +/- {p.tol:g})")
            return out

        while True:
            bad = problems()
            if not bad or rig.now_s - start >= step.within_s:
                break
            rig.step()
        took_ms = (rig.now_s - start) * 1000.0
        name = f"expect.{step.index}"
        if bad:
            msg = f"after {took_ms:.0f} ms: " + "; ".join(bad)
            self.checks.append(CheckResult(name, took_ms, step.within_s * 1000.0, "ms", False,
                                           msg, step.line))  # fmt: skip
            self._end_sessions(rig.now_s)
            raise StepFailed(f"{name} (line {step.line}): {msg}")
        self.checks.append(CheckResult(name, took_ms, step.within_s * 1000.0, "ms", True,
                                       "", step.line))  # fmt: skip

    def _end_sessions(self, t: float) -> None:
        for sess in self.sessions:
            if sess.abort_s is None:
                sess.abort_s = t

    def _apply_efforts(self, t: float) -> None:
        if not self._efforts:
            return
        assert self.rig is not None
        plant: Any = self.rig.plant
        for side, (t0, t1, ramp, fx, fz) in list(self._efforts.items()):
            if t >= t1:
                plant.set_patient_effort(side, 0.0, 0.0)
                del self._efforts[side]
                continue
            k = 1.0
            if ramp > 0:
                k = min(1.0, (t - t0) / ramp, (t1 - t) / ramp)
            plant.set_patient_effort(side, k * fx, k * fz)

    def _drive_fault(self, rig: BenchRig, axis: str) -> None:
        from bench.protocol import NodeFault

        node: Any = rig.host.node("setup" if axis.startswith("setup.") else axis)
        hook = getattr(node, "fault", None) or getattr(node, "_fault", None)
        if hook is None:
            raise BenchError(f"drive_fault: the node of '{axis}' cannot fault")
        try:
            hook(NodeFault.INTERNAL, rig.now_s)
        except TypeError:
            hook(NodeFault.INTERNAL)


def _joint_ranges(rom: RangeOfMotion, machine: JointRanges) -> JointRanges:
    parts = []
    for given, mach in zip((rom.shoulder, rom.elbow, rom.wrist), machine.as_tuple(), strict=True):
        parts.append(given if given is not None else Range(mach.min, mach.max))
    return JointRanges(*parts)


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

"""Synthetic run records from the real kinematics, for the oracle tests.

A good record: the crawl plan started at ``START_S``, the measured joints = the plan + a little
noise, the handle pose = fk of the measured joints, a controller timeline that follows the plan,
every DBC message at its cycle time. Tests then break one thing and expect the oracle to fail.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import replace
from types import MappingProxyType
from typing import Any

import numpy as np

from bench.device import load_device
from bench.device.model import Device
from bench.kinematics import fk
from bench.kinematics.session import BendPlan, CrawlPlan
from bench.protocol import Command, Mode, State
from bench.scenario.model import Check
from bench.scenario.record import (
    CommandSeries,
    Limits,
    RecordBuilder,
    RunRecord,
    SideSample,
    TailSample,
)

START_S = 1.0
DT_S = 0.005
STATE_DT_S = 0.02
NOISE_RAD = math.radians(0.01)
VEL_LIMIT_RAD_S = math.radians(60.0)
FORCE_CAP_N = 200.0


def device() -> Device:
    return load_device()


def check(kind: str, line: int = 42, name: str | None = None, **params: Any) -> Check:
    return Check(kind, name or kind, MappingProxyType(dict(params)), 0, line)


def crawl_record(
    *,
    alternating: bool = False,
    speed: float = 1.0,
    repetitions: int = 1,
    measured_speed: float | None = None,
    measured_alternating: bool | None = None,
    q_scale: float = 1.0,
    seed: int = 0,
    tail_s: float = 1.0,
    rom: Any = None,
) -> tuple[RunRecord, CrawlPlan]:
    """A passive crawl session from START_S to its natural end, then READY for ``tail_s``."""
    dev = device()
    arm = dev.arm
    plan = CrawlPlan(
        arm,
        dev.trajectory,
        speed_scale=speed,
        repetitions=repetitions,
        alternating=alternating,
        rom=rom,
    )
    real = CrawlPlan(
        arm,
        dev.trajectory,
        speed_scale=measured_speed or speed,
        repetitions=repetitions,
        alternating=alternating if measured_alternating is None else measured_alternating,
        rom=rom,
    )
    end = START_S + plan.duration_s + tail_s
    t = np.arange(0.0, end, DT_S)
    rng = np.random.default_rng(seed)
    limits = Limits.from_device(
        dev, rom=rom, joint_velocity_limit_rad_s=VEL_LIMIT_RAD_S, force_cap_N=FORCE_CAP_N
    )
    b = RecordBuilder(arm, scenario="synthetic", dt_s=DT_S, limits=limits)
    tp = np.clip(t - START_S, 0.0, None)
    q_real = [real.joints(tp, i)[0] for i in (0, 1)]
    sides = {}
    for i, name in enumerate(("left", "right")):
        q = q_real[i] * q_scale + rng.normal(0.0, NOISE_RAD, (len(t), 3))
        pose = fk(arm, q_real[i] * q_scale)  # the grip: where the true (scaled) arm puts it
        sides[name] = (q, pose)
    for k, tk in enumerate(t):
        b.sample(
            float(tk),
            left=SideSample(sides["left"][0][k], sides["left"][1][k], 10.0),
            right=SideSample(sides["right"][0][k], sides["right"][1][k], 10.0),
            tail=TailSample(0.0, 0.0, 0.0),
        )
    b.predict(plan, START_S)
    # the console's START and the controller's answer, just before the crawl starts
    mode = Mode.PASSIVE_ALTERNATING if plan.alternating else Mode.PASSIVE_SYNC
    b.hmi_command(START_S - 0.02, int(Command.START), "start", mode=int(mode))
    b.reply(START_S - 0.015, int(Command.START), True, 0, 1)
    _timeline(b, plan, end)
    rec = b.finalise()
    rec.frames = all_frames(rec, end)
    rec.bus_load_t_s = np.arange(1.0, end, 1.0)
    rec.bus_load_pct = np.full(len(rec.bus_load_t_s), 25.0)
    rec.bus_load_mean_pct = 25.0
    return rec, plan


def _timeline(b: RecordBuilder, plan: CrawlPlan, end: float) -> None:
    mode = Mode.PASSIVE_ALTERNATING if plan.alternating else Mode.PASSIVE_SYNC
    for ts in np.arange(0.0, end, STATE_DT_S):
        tp = ts - START_S
        if tp < 0:
            b.controller_state(ts, State.READY, Mode.NONE, 0, 0, 0.0)
        elif tp < plan.stop_time_s:
            cyc = int(plan.cycles(tp))
            b.controller_state(ts, State.RUNNING, mode, 0, cyc, 0.0)
        elif tp < plan.duration_s:
            cyc = int(plan.cycles(tp))
            b.controller_state(ts, State.STOPPING, mode, 0, cyc, 0.0)
        else:
            b.controller_state(ts, State.READY, Mode.NONE, 0, int(plan.cycles(tp)), 0.0)


def all_frames(rec: RunRecord, end: float, slow: Mapping[str, float] | None = None) -> dict:
    """Every cyclic DBC message at its cycle time (``slow``: some at another period)."""
    out = {}
    for name, cyc in rec.cycle_s.items():
        period = (slow or {}).get(name, cyc)
        out[name] = np.arange(0.0, end, period) + 1e-4
    return out


def stopping_record(
    event_kind: str,
    event_t: float,
    *,
    stop: str,
    stop_delay_s: float = 0.02,
    controlled: bool = False,
    commands_off: bool = True,
    fault: int | None = None,
    ramp_s: float = 0.5,
) -> RunRecord:
    """A sync crawl with an event at ``event_t`` and what the controller sent:

    ``stop``: "disable" (after the delay: the drives commanded off when ``commands_off``, the
    handles frozen, the controller in estop_latched or fault), "ramp" (after the delay: the
    controller reports stopping, the crawl ramps down over ``ramp_s`` along its path, then fault
    with ``fault``), or "ignore" (nothing changes). The controller's setpoints are enabled every
    5 ms until then, the stepper's every 10 ms; the bench's HMI heartbeat every 100 ms until the
    event."""
    from bench.protocol import DriveCommand, StepperCommand

    rec, plan = crawl_record(repetitions=2, tail_s=0.0)
    dev = device()
    t = rec.t_s
    t_stop = event_t + stop_delay_s
    off_at = math.inf
    tl = rec.timeline
    if stop == "disable":
        after = t >= t_stop
        for s in rec.sides.values():
            k = int(np.argmax(after))
            s.q_meas_rad[after] = s.q_meas_rad[k]
            s.handle_pose[after] = s.handle_pose[k]
            s.handle_speed_m_s[after] = 0.0
            s.drives_enabled[after] = False
            s.predicted[after] = False
        tl.state[tl.t_s >= t_stop] = (
            State.ESTOP_LATCHED if event_kind == "estop_press" else State.FAULT
        )
        if fault is None and event_kind == "estop_press":
            fault = 1  # FaultCode.ESTOP
        if fault is not None:
            tl.fault[tl.t_s >= t_stop] = fault
        if commands_off:
            off_at = t_stop
    elif stop == "ramp":
        plan.request_stop(t_stop - START_S, ramp_s)
        tp = np.clip(t - START_S, 0.0, None)
        for i, s in enumerate(rec.sides.values()):
            q = plan.joints(tp, i)[0]
            s.q_meas_rad[:] = q
            s.q_pred_rad[:] = q
            s.handle_pose[:] = fk(dev.arm, q)
            v = np.gradient(s.handle_pose[:, :2], t, axis=0)
            s.handle_speed_m_s[:] = np.hypot(v[:, 0], v[:, 1])
        tl.state[(tl.t_s >= t_stop) & (tl.state == State.RUNNING)] = State.STOPPING
        t_fault = t_stop + ramp_s + 0.15
        tl.state[tl.t_s >= t_fault] = State.FAULT
        tl.fault[tl.t_s >= t_fault] = int(fault) if fault is not None else 0
        if commands_off:
            off_at = t_fault
    cycle = np.arange(0.0, float(t[-1]), DT_S)
    for axis in ("left.handle_x", "left.handle_z", "left.handle_phi", "right.handle_x",
                 "right.handle_z", "right.handle_phi"):  # fmt: skip
        cmd = np.where(cycle >= off_at, int(DriveCommand.DISABLE_VOLTAGE),
                       int(DriveCommand.ENABLE_OPERATION))  # fmt: skip
        pos = np.full(len(cycle), 0.5 if "phi" in axis else 1.0)
        rec.commands[axis] = CommandSeries(cycle + 1e-4, cmd, pos, np.zeros(len(cycle)))
    slow = np.arange(0.0, float(t[-1]), 2 * DT_S)
    cmd = np.where(slow >= off_at, int(StepperCommand.DISABLE), int(StepperCommand.ENABLE))
    rec.commands["tail.bend"] = CommandSeries(slow + 1e-4, cmd, np.zeros(len(slow)),
                                              np.zeros(len(slow)))  # fmt: skip
    rec.frames_tx["HMI_Heartbeat"] = np.arange(0.0, event_t + 1e-9, 0.1)
    rec.events.append(_event(event_t, event_kind))
    return rec


def _event(t: float, kind: str) -> Any:
    from bench.scenario.record import Event

    info = {"node": "HMI", "message": "HMI_Heartbeat"} if kind.startswith("heartbeat") else {}
    return Event(t, kind, kind, info)


def bend_record(held_rad: float | None = None, lost_steps: float = 0.0) -> RunRecord:
    """The lateral-bend plan (10 deg, 2 s hold) on the tail; ``held_rad`` caps the stage angle,
    ``lost_steps`` makes the stage fall that many full steps behind its count mid-run."""
    dev = device()
    st = dev.machine.stepper
    limits = Limits.from_device(dev, joint_velocity_limit_rad_s=VEL_LIMIT_RAD_S)
    speed = limits.tail_velocity_limit_rad_s
    plan = BendPlan(math.radians(10.0), 2.0, 1, speed, speed * 4)
    del st
    b = RecordBuilder(dev.arm, dt_s=DT_S, limits=limits)
    t = np.arange(0.0, plan.duration_s + 2.0, DT_S)
    ang, _ = plan.angle(t - 0.5)
    true = ang.copy()
    if held_rad is not None:
        true = np.clip(true, -held_rad, held_rad)
    rep = true.copy()
    rep[t > plan.duration_s / 4] += lost_steps / limits.tail_steps_per_rad
    q0 = np.radians([90.0, 60.0, 20.0])
    pose = fk(dev.arm, q0)
    for k, tk in enumerate(t):
        side = SideSample(q0, pose, 0.0, 0.0)
        b.sample(float(tk), left=side, right=side, tail=TailSample(true[k], rep[k], ang[k]))
    return b.finalise()


def with_sides(rec: RunRecord, **changes: Any) -> RunRecord:
    return replace(rec, **changes)

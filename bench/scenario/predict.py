"""What the machine should have done: sessions read from the record, predicted from the kinematics.

A firmware is never asked what it planned. The sessions come from what the bench's console sent
(``hmi_command`` events) and what the controller answered (``replies``, ``timeline``); the motion
comes from :mod:`bench.kinematics.session` with the device's eq. 4 offsets and scale and the
ramps the requirements state (REQ-MOT-004, REQ-MOT-005, REQ-SAFE-010). The only thing fitted to
the measurement is *when* each motion began, inside windows the requirements bound:

- a crawl starts within REQ-MOT-004's limit after the accepted START, plus an approach move to
  the session's start pose no longer than a quintic at the approach limits;
- a STOP's ramp starts between the STOP command and one Hmi cycle of slack after it;
- a safety stop's ramp starts at most REQ-SAFE-004's report slack before the controller reported
  stopping.

Every fitted time is written to ``record.alignment`` (and judged by the ``crawl_start`` check).
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from bench.device.model import JointRanges, Range
from bench.kinematics.session import CrawlPlan, quintic_move_time
from bench.protocol import Command, Mode, State
from bench.requirements import limit_si, nominal_si, requirement
from bench.scenario.record import RunRecord

log = logging.getLogger(__name__)

CRAWL_MODES = (Mode.PASSIVE_SYNC, Mode.PASSIVE_ALTERNATING)
#: the STOP's ramp begins within this of the STOP command (the console's frame + one cycle)
STOP_SLACK_S = 0.015
#: a safety stop's ramp begins at most this long before the controller reports stopping
SAFETY_REPORT_SLACK_S = 0.03
#: a free start search looks this far past the allowed window (to report how late it was)
LATE_SEARCH_S = 5.0
#: samples of the crawl fitted for the start (the first FIT_SPAN_S of it)
FIT_SPAN_S = 20.0
#: the arms are at a session's start pose when every joint is this close to it (rad)
START_POSE_TOL_RAD = math.radians(0.5)
#: the crawl may begin this long before the arms are within START_POSE_TOL_RAD (its ramp is
#: slow at first)
AT_START_SLACK_S = 0.3
#: a crawl shorter than this before the session ended is not fitted (too little to align)
MIN_CRAWL_S = 0.3


_MACHINE: dict[str, Any] = {"record": None, "q": {}}


def machine_joints(record: RunRecord, side: str) -> Any:
    """(N, 3) the machine's motion in the firmware's joints: the closed-form IK of the measured
    handle pose with the arm chain the firmware was told (NaN where there is no pose). It is
    the patient's measured joints when the patient is that chain. Kept for one record."""
    if _MACHINE["record"] is not record:
        _MACHINE["record"], _MACHINE["q"] = record, {}
    cache: dict[str, Any] = _MACHINE["q"]
    got = cache.get(side)
    if got is None or len(got) != len(record.t_s):
        from bench.kinematics import ik

        pose = record.sides[side].handle_pose
        q = np.full((len(pose), 3), np.nan)
        ok = np.isfinite(pose).all(axis=1)
        if ok.any():
            q[ok] = ik(record.arm, pose[ok]).q
        cache[side] = got = q
    return got


def at_start_pose(record: RunRecord, plan: CrawlPlan, t_from: float, t_to: float) -> float | None:
    """The first time in [t_from, t_to] when both arms are at the session's start pose."""
    t = record.t_s
    m = (t >= t_from) & (t <= t_to)
    if not m.any():
        return None
    near = np.ones(int(m.sum()), dtype=bool)
    for k, side in enumerate(("left", "right")):
        q0, _, _ = plan.joints(np.array([0.0]), k)
        d = np.abs(machine_joints(record, side)[m] - q0[0])
        near &= np.nan_to_num(d, nan=np.inf).max(axis=1) < START_POSE_TOL_RAD
    hit = np.flatnonzero(near)
    return float(t[m][hit[0]]) if hit.size else None


@dataclass
class Session:
    """One START the bench sent, with what the controller did with it."""

    mode: Mode
    speed: float
    repetitions: int  # 0: until STOP
    rom: JointRanges | None
    resistance: float
    t_command: float
    t_accepted: float | None = None
    t_stop_command: float | None = None  # an HMI STOP while the session ran
    t_left_running: float | None = None  # the first Controller_State after it not running
    left_for: int | None = None  # the state it left RUNNING for

    @property
    def crawl(self) -> bool:
        return self.mode in CRAWL_MODES


def _rom(info: Any) -> JointRanges | None:
    rows = info.get("rom")
    if not rows:
        return None
    return JointRanges(*(Range(float(lo), float(hi)) for lo, hi in rows))


def sessions_of(record: RunRecord) -> list[Session]:
    """Every START the controller accepted, in order, with how it ended: the next accepted
    STOP, or the first Controller_State after it that is not running (a refused command ends
    nothing)."""
    accepted = record.accepted_commands()
    out: list[Session] = []
    tl = record.timeline
    for k, ev in enumerate(accepted):
        if int(ev.info.get("command", -1)) != int(Command.START):
            continue
        info = ev.info
        raw = int(info.get("mode", 0))
        reply = record.answer(ev)
        assert reply is not None
        s = Session(
            mode=Mode(raw) if raw in Mode._value2member_map_ else Mode.NONE,
            speed=float(info.get("speed", 1.0)),
            repetitions=int(info.get("repetitions", 0)),
            rom=_rom(info),
            resistance=float(info.get("resistance", 0.0)),
            t_command=ev.t_s,
            t_accepted=reply.t_s,
        )
        for e in accepted[k + 1 :]:
            cmd = int(e.info.get("command", -1))
            if cmd == int(Command.STOP):
                s.t_stop_command = e.t_s
                break
            if cmd == int(Command.START):
                break
        t_acc = reply.t_s
        after = np.flatnonzero((tl.t_s > t_acc) & (tl.state != int(State.RUNNING)))
        running = np.flatnonzero((tl.t_s >= t_acc) & (tl.state == int(State.RUNNING)))
        if running.size:
            after = after[after > running[0]]
            if after.size:
                s.t_left_running = float(tl.t_s[after[0]])
                s.left_for = int(tl.state[after[0]])
        ended = s.t_left_running
        stop = s.t_stop_command
        if stop is not None and ended is not None and stop > ended + STOP_SLACK_S:
            s.t_stop_command = None  # the session had ended already
        out.append(s)
    return out


def plan_of(record: RunRecord, session: Session) -> CrawlPlan:
    """The session's motion as the requirements state it (ValueError when it cannot run)."""
    if record.trajectory is None:
        raise ValueError("the record has no crawl trajectory")
    return CrawlPlan(
        record.arm,
        record.trajectory,
        speed_scale=session.speed,
        repetitions=session.repetitions or 10_000,
        alternating=session.mode is Mode.PASSIVE_ALTERNATING,
        ramp_s=nominal_si("REQ-MOT-004"),
        rom=session.rom,
    )


def approach_s(record: RunRecord, plan: CrawlPlan, t_s: float) -> float:
    """The longest approach move REQ-MOT-004 allows from where the arms are at ``t_s``."""
    i = int(np.clip(np.searchsorted(record.t_s, t_s), 0, max(len(record.t_s) - 1, 0)))
    if not len(record.t_s):
        return 0.0
    from bench.kinematics import fk

    par = requirement("REQ-MOT-004").parameters
    jv, ja = par["approach_joint_speed_rad_s"], par["approach_joint_accel_rad_s2"]
    lv, la = par["approach_linear_speed_m_s"], par["approach_linear_accel_m_s2"]
    longest = 0.0
    for k, side in enumerate(("left", "right")):
        s = record.sides.get(side)
        if s is None or not np.isfinite(machine_joints(record, side)[i]).all():
            continue
        q0, _, _ = plan.joints(np.array([0.0]), k)
        dq = np.abs(q0[0] - machine_joints(record, side)[i])
        longest = max(longest, *(quintic_move_time(float(d), jv, ja) for d in dq))
        p0 = fk(record.arm, q0[0])
        pose = record.sides[side].handle_pose[i]
        # per axis, as the requirement states: handle x and z, grip rotation, and each joint
        d_x, d_z = abs(float(p0[0] - pose[0])), abs(float(p0[1] - pose[1]))
        d_rot = abs(float(p0[2] - pose[2]))
        longest = max(longest, quintic_move_time(d_x, lv, la), quintic_move_time(d_z, lv, la),
                      quintic_move_time(d_rot, jv, ja))  # fmt: skip
    return longest


def _cost(record: RunRecord, plan: CrawlPlan, t0: float, end: float, stride: int) -> float:
    t = record.t_s[::stride]
    m = (t >= t0) & (t <= min(end, t0 + FIT_SPAN_S))
    if m.sum() < 5:
        return math.inf
    err = 0.0
    for k, side in enumerate(("left", "right")):
        q, _, _ = plan.joints(t[m] - t0, k)
        d = q - machine_joints(record, side)[::stride][m]
        err += float(np.nanmean(d * d))
    return err


def _argmin(f: Any, lo: float, hi: float, step: float) -> float:
    grid = np.arange(lo, hi + step * 0.5, step)
    if not len(grid):
        return lo
    costs = [f(float(x)) for x in grid]
    return float(grid[int(np.argmin(costs))])


def predict(record: RunRecord) -> list[tuple[CrawlPlan, float, float | None]]:
    """Each crawl session's plan, the bench time its crawl starts and where its prediction ends;
    the alignment of each is appended to ``record.alignment``."""
    out: list[tuple[CrawlPlan, float, float | None]] = []
    start_limit = limit_si("REQ-MOT-004")
    for n, s in enumerate(sessions_of(record)):
        if not s.crawl or s.t_accepted is None:
            continue
        try:
            plan = plan_of(record, s)
        except ValueError as exc:
            log.warning("%s: no prediction for session %d: %s", record.scenario, n + 1, exc)
            continue
        t_acc = s.t_accepted
        appr = approach_s(record, plan, t_acc)
        stop_at = [x for x in (s.t_stop_command, s.t_left_running) if x is not None]
        last = float(record.t_s[-1]) if len(record.t_s) else t_acc
        fit_end = min(stop_at) if stop_at else last
        entry: dict[str, Any] = {
            "session": n + 1, "mode": s.mode.name.lower(), "speed": s.speed,
            "repetitions": s.repetitions, "t_command_s": s.t_command, "t_accepted_s": t_acc,
            "approach_s": appr, "at_start_s": None, "window_s": None, "start_s": None,
            "start_used_s": None, "late_s": 0.0, "end_s": fit_end,
        }  # fmt: skip
        t_at = at_start_pose(record, plan, t_acc, fit_end)
        if t_at is None or t_at > fit_end - MIN_CRAWL_S:
            why = (
                "the arms never reached its start pose"
                if t_at is None
                else (f"it ended {fit_end - t_at:.3f} s after the arms reached its start pose")
            )
            entry["end"] = f"ended at t={fit_end:.4f} s before its crawl began ({why})"
            record.alignment.append(entry)
            continue
        entry["at_start_s"] = t_at
        lo = max(t_acc - 0.005, t_at - AT_START_SLACK_S)
        hi = max(lo, t_acc + appr) + start_limit
        entry["window_s"] = [lo, hi]

        def coarse(t0: float, p: CrawlPlan = plan, end: float = fit_end) -> float:
            return _cost(record, p, t0, end, 10)

        def fine(t0: float, p: CrawlPlan = plan, end: float = fit_end) -> float:
            return _cost(record, p, t0, end, 1)

        free = _argmin(coarse, lo, max(lo, min(hi + LATE_SEARCH_S, fit_end - MIN_CRAWL_S)), 0.01)
        free = _argmin(fine, free - 0.012, free + 0.012, 0.0005)
        used = min(max(free, lo), hi)
        end: float | None = None
        how = "to its natural end"
        if s.t_stop_command is not None and s.t_stop_command >= used:
            t_stop = s.t_stop_command
            window = (t_stop, t_stop + STOP_SLACK_S)
            delta = _fit_stop(record, lambda s=s: plan_of(record, s), used, window, None)
            plan.request_stop(delta - used)
            how = f"stopped at t={delta:.4f} s (STOP sent at {t_stop:.4f} s)"
            entry["stop_s"] = delta
        elif s.t_left_running is not None and s.left_for == int(State.STOPPING):
            t_rep = s.t_left_running
            ramp = nominal_si("REQ-SAFE-010")
            natural = used + plan.stop_time_s
            if t_rep < natural - 0.05:  # a safety stop, not the end of the repetitions
                window = (t_rep - SAFETY_REPORT_SLACK_S, t_rep)
                delta = _fit_stop(record, lambda s=s: plan_of(record, s), used, window, ramp)
                plan.request_stop(delta - used, ramp)
                how = f"safety stop at t={delta:.4f} s (reported at {t_rep:.4f} s)"
                entry["stop_s"] = delta
                end = _first_state_after(record, t_rep, (State.FAULT, State.ESTOP_LATCHED))
        elif s.t_left_running is not None:  # straight to fault or e-stop: no ramp to predict
            end = s.t_left_running
            first = _first_event_after(record, used)
            if first is not None:
                end = min(end, first)
            how = f"ended at t={end:.4f} s ({_state_name(s.left_for)})"
        entry.update(start_s=free, start_used_s=used, late_s=max(0.0, free - hi), end=how)
        record.alignment.append(entry)
        out.append((plan, used, end))
    return out


def _fit_stop(
    record: RunRecord,
    make: Any,
    t0: float,
    window: tuple[float, float],
    ramp: float | None,
) -> float:
    """The bench time in ``window`` at which the stop ramp best fits the measured joints
    (``make()`` builds a fresh plan of the session)."""
    span = (ramp if ramp is not None else nominal_si("REQ-MOT-005")) + 0.3

    def cost(t_stop: float) -> float:
        p = make()
        p.request_stop(t_stop - t0, ramp)
        t = record.t_s
        m = (t >= window[0]) & (t <= window[1] + span)
        if m.sum() < 3:
            return math.inf
        err = 0.0
        for k, side in enumerate(("left", "right")):
            q, _, _ = p.joints(t[m] - t0, k)
            d = q - machine_joints(record, side)[m]
            err += float(np.nanmean(d * d))
        return err

    return _argmin(cost, window[0], window[1], 0.0005)


def _first_state_after(record: RunRecord, t: float, states: tuple[State, ...]) -> float | None:
    tl = record.timeline
    hit = np.flatnonzero((tl.t_s >= t) & np.isin(tl.state, [int(x) for x in states]))
    return float(tl.t_s[hit[0]]) if hit.size else None


def _first_event_after(record: RunRecord, t: float) -> float | None:
    from bench.scenario.record import BUS_FAULT_START, DRIVE_FAULT, ESTOP_PRESS

    evs = [e.t_s for e in record.events_of(ESTOP_PRESS, DRIVE_FAULT, BUS_FAULT_START) if e.t_s > t]
    return min(evs) if evs else None


def _state_name(v: int | None) -> str:
    if v is None or v not in State._value2member_map_:
        return f"state {v}"
    return State(v).name.lower()

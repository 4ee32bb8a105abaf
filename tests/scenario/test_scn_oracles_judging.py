"""The checks added for judging a firmware by its frames: each passes a good synthetic run and
fails a faulty one with the message a user reads (value, limit, what and when)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scn_synth import bend_record, check, crawl_record

from bench.protocol import Command, DriveCommand, FaultCode, Mode, State
from bench.report.results import CheckResult
from bench.scenario import oracles as O
from bench.scenario.record import (
    HMI_COMMAND,
    SETUP_TARGETS,
    CommandSeries,
    Event,
    Rejection,
    Reply,
    RunRecord,
    SetupRecord,
)


def one(rec: RunRecord, kind: str, **params: object) -> CheckResult:
    got = O.judge_check(rec, check(kind, **params))
    return next((r for r in got if not r.passed), got[0])


def fails(r: CheckResult, *fragments: str) -> None:
    assert not r.passed, r.describe()
    for f in fragments:
        assert f in r.message, r.message


@pytest.fixture(scope="module")
def base() -> RunRecord:
    return crawl_record()[0]


def _copy(rec: RunRecord) -> RunRecord:
    import copy

    return copy.deepcopy(rec)


def _command(t: float, cmd: Command, **info: object) -> Event:
    return Event(t, HMI_COMMAND, cmd.name.lower(), {"command": int(cmd), **info})


# -- conformance and replies --------------------------------------------------------------------


def test_conformance_fails_on_a_bad_controller_frame_outside_any_fault(base: RunRecord) -> None:
    rec = _copy(base)
    assert one(rec, "conformance").passed
    rec.rejections.append(Rejection(2.0, "crc", "LeftHandleX_Setpoint"))
    r = one(rec, "conformance")
    fails(
        r,
        "1 frame(s) of the controller failed their checks",
        "LeftHandleX_Setpoint (crc) at t=2.000",
    )
    assert r.requirements == () or r.unit == "frames"


def test_conformance_ignores_a_rejection_inside_an_injected_fault(base: RunRecord) -> None:
    from bench.scenario.record import BUS_FAULT_END, BUS_FAULT_START

    rec = _copy(base)
    info = {"fault": "corrupt", "message": "LeftHandleX_Setpoint", "node": None, "direction": "rx"}
    rec.events += [Event(1.9, BUS_FAULT_START, "x", info), Event(2.2, BUS_FAULT_END, "x", info)]
    rec.rejections.append(Rejection(2.0, "crc", "LeftHandleX_Setpoint"))
    assert one(rec, "conformance").passed


def test_every_command_needs_a_reply_naming_it_in_time(base: RunRecord) -> None:
    rec = _copy(base)
    rec.events.append(_command(1.0, Command.START, mode=1))
    rec.replies.append(Reply(1.004, int(Command.START), True, 0, 1))
    assert one(rec, "command_replies").passed
    rec.replies[-1] = Reply(1.035, int(Command.START), True, 0, 1)
    fails(one(rec, "command_replies"), "start at t=1.000 s answered after 35 ms")
    rec.replies[-1] = Reply(1.004, int(Command.STOP), True, 0, 1)
    fails(one(rec, "command_replies"), "start at t=1.000 s got no reply naming it")


# -- what the firmware commanded -----------------------------------------------------------------


def _setpoints(rec: RunRecord, positions: np.ndarray, axis: str = "left.handle_x") -> None:
    t = np.arange(len(positions)) * 0.005 + 1.0
    cmd = np.full(len(t), int(DriveCommand.ENABLE_OPERATION))
    rec.commands[axis] = CommandSeries(t, cmd, positions, np.zeros(len(t)))


def test_a_setpoint_jump_fails_the_acceleration_limit(base: RunRecord) -> None:
    rec = _copy(base)
    smooth = 1.0 + 0.05 * np.sin(np.linspace(0.0, 3.0, 400))
    _setpoints(rec, smooth)
    assert all(r.passed for r in O.judge_check(rec, check("setpoint_limits")))
    jump = smooth.copy()
    jump[200:] += 0.004  # 4 mm in one 5 ms cycle: a hard step
    _setpoints(rec, jump)
    r = one(rec, "setpoint_limits")
    fails(r, "setpoint_limits.linear", "left.handle_x setpoint", "of 5 m/s^2 >")
    assert r.requirements == ("REQ-ROM-003",)


def test_a_feed_forward_that_is_not_the_setpoints_rate_fails(base: RunRecord) -> None:
    rec = _copy(base)
    t = np.arange(400) * 0.005
    pos = 1.0 + 0.05 * np.sin(t * 2.0)
    _setpoints(rec, np.round(pos, 5))  # the signal's 0.01 mm steps
    c = rec.commands["left.handle_x"]
    c.velocity[:] = np.round(0.1 * np.cos(t * 2.0), 4)
    r = one(rec, "setpoint_feedforward")
    assert r.passed, r.message
    assert O.CHECK_KINDS["setpoint_feedforward"].requirements({}) == ("REQ-ROM-006",)
    c.velocity[:] *= -1.0  # the sign of the drive's axis forgotten
    fails(
        one(rec, "setpoint_feedforward"),
        "left.handle_x VelocityFF",
        "where its position setpoints move at",
        "of the 0.01 m/s allowed > 100%",
    )
    _setpoints(rec, np.full(400, 1.2), axis="right.handle_phi")  # holding still ...
    rec.commands["left.handle_x"].velocity[:] = np.round(0.1 * np.cos(t * 2.0), 4)
    rec.commands["right.handle_phi"].velocity[:] = 0.2  # ... with a feed-forward left over
    fails(one(rec, "setpoint_feedforward"), "right.handle_phi VelocityFF +0.2000 rad/s",
          "move at +0.0000 rad/s")  # fmt: skip


def _approach(rec: RunRecord, duration_s: float, d: float = 0.05) -> None:
    """The left handle's X moved by ``d`` along a quintic of ``duration_s`` while the
    controller reports setup."""
    n = int(round((duration_s + 0.5) / 0.005))
    tau = np.clip((np.arange(n) * 0.005) / duration_s, 0.0, 1.0)
    x = 1.0 + d * (10 * tau**3 - 15 * tau**4 + 6 * tau**5)
    _setpoints(rec, np.round(x, 5))
    c = rec.commands["left.handle_x"]
    tl = rec.timeline
    tl.state[(tl.t_s >= c.t_s[0] - 0.02) & (tl.t_s <= c.t_s[-1] + 0.02)] = int(State.SETUP)


def test_an_approach_faster_than_its_bounds_fails(base: RunRecord) -> None:
    rec = _copy(base)
    rec.alignment = []
    _approach(rec, 1.5)  # 0.05 m: 0.063 m/s, 0.13 m/s^2 at most
    r = one(rec, "approach_limits")
    assert r.passed, r.message
    assert O.CHECK_KINDS["approach_limits"].requirements({}) == ("REQ-MOT-009",)
    _approach(rec, 0.5)  # the same move in a third of the time: 0.51 m/s^2
    fails(
        one(rec, "approach_limits"),
        "left.handle_x setpoint acceleration",
        "in an approach move",
        "of its 0.2 m/s^2 > 115%",
    )
    rec.timeline.state[:] = int(State.RUNNING)  # not an approach: the crawl's own limits apply
    assert "no approach move seen" in one(rec, "approach_limits").message


def test_a_setpoint_beyond_the_travel_fails(base: RunRecord) -> None:
    rec = _copy(base)
    _setpoints(rec, np.full(100, 1.62))  # the travel ends at 1.60 m
    r = next(x for x in O.judge_check(rec, check("setpoint_limits")) if x.name.endswith("travel"))
    fails(r, "left.handle_x setpoint 1.62000", "20.000 mm outside the travel")


# -- the state machine, sessions, starts and stops -------------------------------------------------


def test_state_machine_wants_a_command_for_a_commanded_change_and_no_fault_outside_fault(
    base: RunRecord,
) -> None:
    rec = _copy(base)
    rec.replies[:] = [r for r in rec.replies if r.command != int(Command.START)]
    # ready -> running with no START accepted: the firmware started by itself
    fails(one(rec, "state_machine"), "ready -> running with no accepted START since t=")
    rec = _copy(base)
    tl = rec.timeline
    k = int(np.searchsorted(tl.t_s, 0.999))
    tl.fault[k - 5 : k] = int(FaultCode.ESTOP)  # ready, but still showing a fault
    fails(one(rec, "state_machine"), "ready with fault estop")
    tl.fault[:] = 0
    tl.state[: k - 5] = int(State.ESTOP_LATCHED)  # unlatched with no RESET
    tl.state[k - 5 : k] = int(State.IDLE)
    fails(one(rec, "state_machine"), "estop_latched -> idle with no accepted RESET")


def test_state_machine_wants_mode_none_where_no_session_runs(base: RunRecord) -> None:
    rec = _copy(base)
    tl = rec.timeline
    assert one(rec, "state_machine").passed
    ready = np.flatnonzero(tl.state == int(State.READY))
    assert ready.size, "the synthetic record reports ready"
    tl.mode[ready[-3:]] = int(Mode.PASSIVE_SYNC)  # the ended session's mode left in ready
    fails(one(rec, "state_machine"), "ready in mode passive_sync (no session runs)")


def test_command_replies_refuses_a_second_answer_and_an_unsolicited_one(base: RunRecord) -> None:
    rec = _copy(base)
    assert one(rec, "command_replies").passed
    first = next(r for r in rec.replies if r.command == int(Command.START))
    rec.replies.append(Reply(first.t_s + 0.01, int(Command.START), False, 1, 2))
    fails(one(rec, "command_replies"), "answered more than once (again at t=0.995 s)")
    rec = _copy(base)
    rec.replies.append(Reply(5.0, int(Command.STOP), True, 0, 2))
    fails(one(rec, "command_replies"), "a reply naming stop at t=5.000 s answers no command")


def test_state_machine_refuses_an_impossible_transition_and_an_unknown_value(
    base: RunRecord,
) -> None:
    rec = _copy(base)
    assert one(rec, "state_machine").passed
    tl = rec.timeline
    k = int(np.searchsorted(tl.t_s, 0.999))
    tl.state[:k] = int(State.IDLE)  # idle straight into running, with no setup
    fails(one(rec, "state_machine"), "idle -> running")
    tl.state[:k] = int(State.READY)
    tl.mode[k + 3] = 9
    fails(one(rec, "state_machine"), "Mode 9 is in no DBC table")


def _sessions(rec: RunRecord, starts: list[float]) -> None:
    rec.replies[:] = [r for r in rec.replies if r.command != int(Command.START)]  # the base's
    rec.replies.extend(Reply(t, int(Command.START), True, 0, k) for k, t in enumerate(starts))


def test_sessions_counts_the_ones_that_ran(base: RunRecord) -> None:
    rec = _copy(base)
    _sessions(rec, [0.99])
    assert one(rec, "sessions", min=1).passed
    fails(one(rec, "sessions", min=2), "1 session(s) ran (1 START accepted), < 2")


def _alignment(rec: RunRecord, **entry: object) -> None:
    a = {"session": 1, "mode": "passive_sync", "speed": 1.0, "repetitions": 1,
         "t_command_s": 0.99, "t_accepted_s": 1.0, "approach_s": 0.0, "at_start_s": 1.0,
         "window_s": [0.995, 1.1], "start_s": 1.005, "start_used_s": 1.005, "late_s": 0.0,
         "end": "to its natural end", "end_s": 30.0}  # fmt: skip
    a.update(entry)
    rec.alignment[:] = [a]


def test_crawl_start_late_and_never(base: RunRecord) -> None:
    rec = _copy(base)
    _alignment(rec)
    assert one(rec, "crawl_start").passed
    _alignment(rec, start_s=1.3)
    fails(
        one(rec, "crawl_start"),
        "300.0 ms after the 0.000 s approach its limits allow",
        "> limit 100 ms",
    )
    _alignment(rec, at_start_s=None, start_s=None, end="ended at t=30.0 s before its crawl began")
    fails(one(rec, "crawl_start"), "never reached the session's start pose in the 29.00 s it ran")


def test_cycle_count_per_session_from_zero_to_the_repetitions(base: RunRecord) -> None:
    rec = _copy(base)
    _alignment(rec)
    assert one(rec, "cycle_count").passed
    _alignment(rec, repetitions=2)
    fails(one(rec, "cycle_count"), "1 completed cycle(s), expected 2")
    _alignment(rec)
    tl = rec.timeline
    tl.cycle_count[tl.state == int(State.RUNNING)] += 1  # not reset for the new session
    fails(one(rec, "cycle_count"), "the session's first running frame counts 1, not 0")


def test_stop_ramp_too_slow_or_never_ready(base: RunRecord) -> None:
    rec = _copy(base)
    tl = rec.timeline
    t_stop = 10.001
    rec.events.append(_command(t_stop, Command.STOP))
    tl.state[tl.t_s >= t_stop] = int(State.STOPPING)
    tl.state[tl.t_s >= t_stop + 2.1] = int(State.READY)
    assert one(rec, "stop_ramp").passed
    tl.state[tl.t_s >= t_stop] = int(State.STOPPING)
    tl.state[tl.t_s >= t_stop + 3.5] = int(State.READY)
    fails(one(rec, "stop_ramp"), "ready 3.5", "> limit 3 s")
    tl.state[tl.t_s >= t_stop] = int(State.STOPPING)
    fails(one(rec, "stop_ramp"), "never ready afterwards (last state stopping)")


# -- setup, bend, active ----------------------------------------------------------------------


def test_setup_axes_and_the_start_pose_at_ready(base: RunRecord) -> None:
    rec = _copy(base)
    n = len(rec.t_s)
    rec.setup = SetupRecord(np.tile([0.55, 0.25, 0.90], (n, 1)))
    rec.events.append(Event(0.0, SETUP_TARGETS, "t", {"bed_lift": 0.55, "support_height": 0.25,
                                                      "support_fore_aft": 0.90}))  # fmt: skip
    rec.events.append(_command(0.1, Command.SETUP))
    rec.replies.append(Reply(0.104, int(Command.SETUP), True, 0, 1))
    tl = rec.timeline
    tl.state[(tl.t_s > 0.1) & (tl.t_s < 0.5)] = int(State.SETUP)
    good = O.judge_check(rec, check("setup"))
    assert all(r.passed for r in good), [r.message for r in good]
    rec.setup.position_m[:, 1] = 0.253  # the support 3 mm off its target
    fails(one(rec, "setup"), "support_height is 3.000 mm from its target 0.2500 m", "> 1 mm")


def test_bend_hold_shorter_than_asked() -> None:
    rec = bend_record()  # the plan holds each target 2 s
    rec.events.append(_command(0.0, Command.START, mode=int(Mode.LATERAL_BEND),
                               bend_rad=math.radians(10), hold_s=2.0, repetitions=1))  # fmt: skip
    rec.replies.append(Reply(0.005, int(Command.START), True, 0, 1))
    assert one(rec, "bend_hold").passed, one(rec, "bend_hold").message
    rec.events[-1] = _command(0.0, Command.START, mode=int(Mode.LATERAL_BEND),
                              bend_rad=math.radians(10), hold_s=5.0, repetitions=1)  # fmt: skip
    fails(one(rec, "bend_hold"), "asked 5 s")


def _active_record(level: int) -> RunRecord:
    """The admittance model of REQ-ACT-001 run at ``level``, as a record: a 40 N pull along the
    crawl path's start."""
    from bench.device import load_device
    from bench.kinematics import crawl, fk, jacobian
    from bench.requirements import requirement

    rec, _ = crawl_record()
    dev = load_device()
    p = requirement("REQ-ACT-001").parameters
    t = rec.t_s
    tau = rate = 0.0
    poses = np.zeros((len(t), 3))
    force = np.zeros((len(t), 2))
    q0, dq0, _ = crawl(rec.arm, dev.trajectory, np.array([0.0]), check_range=False)
    v0 = jacobian(rec.arm, q0)[0] @ dq0[0]
    along = np.array([v0[0], -v0[1]]) / float(np.hypot(v0[0], v0[1]))  # the path's way
    for i, ti in enumerate(t):
        f = 40.0 * along if 1.5 <= ti <= 8.0 else np.zeros(2)
        force[i] = f
        q, dq, _ = crawl(rec.arm, dev.trajectory, np.array([tau]), check_range=False)
        vel = jacobian(rec.arm, q)[0] @ dq[0]
        d = np.array([vel[0], -vel[1]])
        pull = float(f @ d) / max(float(np.hypot(*d)), 1e-9) * 2  # both sides pull
        pull = math.copysign(max(abs(pull) - p["dead_band_N"], 0.0), pull)
        damping = p["damping_Ns_per_level"] * (1 + level)
        rate = min(max(rate + (pull - damping * rate) / p["mass_kg"] * rec.dt_s, 0.0), 2.0)
        tau += rate * rec.dt_s
        poses[i] = fk(rec.arm, q[0])
    for s in rec.sides.values():
        s.handle_pose[:] = poses
        s.handle_force_xz_N = force.copy()
    rec.trajectory = dev.trajectory
    rec.events.append(_command(0.995, Command.START, mode=int(Mode.ACTIVE),
                               resistance=level / 10.0, repetitions=0))  # fmt: skip
    rec.replies.append(Reply(1.0, int(Command.START), True, 0, 1))
    return rec


def test_active_mode_follows_the_admittance_at_its_resistance() -> None:
    rec = _active_record(3)
    r = one(rec, "active")
    assert r.passed, r.message
    ignored = _active_record(3)
    ignored.events[-1] = _command(0.995, Command.START, mode=int(Mode.ACTIVE), resistance=0.8,
                                  repetitions=0)  # fmt: skip
    fails(one(ignored, "active"), "at resistance level 8", "> limit 0.06 s")


def test_active_mode_is_judged_on_the_force_frames_the_firmware_read() -> None:
    """The model integrates what the firmware was told (the sensors' frames), not the bench's
    own readings of the plant, which draw the sensors' noise apart."""
    rec = _active_record(3)
    for side, s in rec.sides.items():
        rec.force_frames[side] = np.column_stack([rec.t_s - 0.001, s.handle_force_xz_N])
        s.handle_force_xz_N = s.handle_force_xz_N * 0.7  # what the bench read differs
    r = one(rec, "active")
    assert r.passed and "forces: the force frames the firmware read" in r.message, r.message
    rec.force_frames.clear()  # an older record: the bench's readings, here 30 % short
    fails(one(rec, "active"), "forces: the bench's force readings")


# -- the wall clock -------------------------------------------------------------------------------


def test_cycle_times_on_the_wall_clock_allow_the_benchs_own_jitter(base: RunRecord) -> None:
    from bench.scenario.oracles.bus import bench_jitter

    rec = _copy(base)
    assert bench_jitter(rec) == (0.0, "")
    rec.clock = "realtime"
    rng = np.random.default_rng(1)
    rec.lag_t_s = np.arange(1, 2001) * 0.01
    rec.lag_s = np.abs(rng.normal(0, 0.0005, 2000))
    allow, how = bench_jitter(rec)
    assert 0.002 < allow < 0.006 and "wall clock: allowing" in how and "lateness" in how


def _lagging(base: RunRecord, worst_s: float) -> RunRecord:
    rec = _copy(base)
    rec.clock = "realtime"
    rec.lag_t_s = np.arange(1, 201) * 0.01
    rec.lag_s = np.full(200, 0.0004)
    rec.lag_s[120:135] = np.linspace(0.01, worst_s, 15)
    return rec


def test_wall_clock_fails_a_run_the_bench_could_not_keep_in_time(base: RunRecord) -> None:
    from bench.scenario.oracles.wall_clock import max_lag_s

    assert max_lag_s() == 0.045  # REQ-SAFE-006's 50 ms less a status cycle
    ok = one(_lagging(base, 0.040), "wall_clock")
    assert ok.passed and "within 40.0 ms" in ok.message, ok.message
    bad = one(_lagging(base, 0.340), "wall_clock")
    fails(bad, "the bench fell 340 ms behind the wall clock at t=1.350 s", "the host was too busy")
    # on the virtual clock it has nothing to judge (an implicit check then says nothing)
    assert not one(base, "wall_clock").judged


def test_setpoint_rates_on_the_wall_clock_take_a_frame_per_cycle(base: RunRecord) -> None:
    """On the wall clock a busy bench polls setpoints late and in bursts: rates are per frame
    (one DBC cycle each), not per the bench's stamps (no inf %), and a real jump still fails."""
    rec = _copy(base)
    rec.clock = "realtime"
    smooth = 1.0 + 0.05 * np.sin(np.linspace(0.0, 3.0, 400))
    _setpoints(rec, smooth)
    c = rec.commands["left.handle_x"]
    c.t_s[100] = c.t_s[101]  # two frames polled late, in one step: one stamp
    c.t_s[200:] += 0.030  # a 30 ms stall of the bench
    for r in O.judge_check(rec, check("setpoint_limits")):
        assert r.passed and "inf" not in r.message, r.message
    jump = smooth.copy()
    jump[250:] += 0.004
    _setpoints(rec, jump)
    fails(one(rec, "setpoint_limits"), "setpoint_limits.linear", "left.handle_x setpoint")


def test_reported_phase_and_cycles_against_the_crawl(base: RunRecord) -> None:
    rec = _copy(base)
    _alignment(rec)
    tl = rec.timeline
    # the synthetic timeline's phase is 0: put the crawl's phase in, then break it
    from bench.kinematics.session import CrawlPlan

    assert rec.trajectory is None
    from bench.device import load_device

    rec.trajectory = load_device().trajectory
    plan = CrawlPlan(rec.arm, rec.trajectory, speed_scale=1.0, repetitions=1)
    tau, _, _ = plan.wave_time(tl.t_s - 1.005)
    tl.phase[:] = np.mod(tau / plan.period_s, 1.0)
    assert one(rec, "reported_phase").passed, one(rec, "reported_phase").message
    tl.phase[:] = np.mod(tl.phase + 0.05, 1.0)  # a phase 5 % of a cycle ahead
    fails(one(rec, "reported_phase"), "off by 0.0500 cycles, limit 0.01")


def test_state_machine_refuses_running_in_another_mode(base: RunRecord) -> None:
    rec = _copy(base)
    rec.events.append(_command(0.99, Command.START, mode=int(Mode.PASSIVE_ALTERNATING)))
    rec.replies.append(Reply(0.995, int(Command.START), True, 0, 1))
    fails(
        one(rec, "state_machine"),
        "running in mode passive_sync, the START asked for passive_alternating",
    )


def test_conformance_refuses_another_protocol_version(base: RunRecord) -> None:
    rec = _copy(base)
    rec.protocol_dbc = (1, 0, 0)
    rec.protocol_seen = [[0.1, 1.0, 0.0, -1.0], [1.0, 1.0, 0.0, 0.0]]
    assert one(rec, "conformance").passed
    rec.protocol_seen.append([2.0, 1.0, 1.0, 0.0])
    fails(
        one(rec, "conformance"), "announced protocol version 1.1.0 at t=2.000 s, the DBC's is 1.0.0"
    )


def test_bend_must_end_back_at_zero() -> None:
    rec = bend_record()
    rec.events.append(_command(0.0, Command.START, mode=int(Mode.LATERAL_BEND),
                               bend_rad=math.radians(10), hold_s=2.0, repetitions=1))  # fmt: skip
    rec.replies.append(Reply(0.005, int(Command.START), True, 0, 1))
    tl = rec.timeline
    t = np.arange(0.0, float(rec.t_s[-1]), 0.02)
    state = np.where(t < 0.2, int(State.READY), int(State.RUNNING))
    end = float(rec.t_s[-1]) - 1.0
    state = np.where(t >= end, int(State.READY), state)
    zeros = np.zeros(len(t), dtype=np.int64)
    tl.t_s, tl.state, tl.mode, tl.fault, tl.cycle_count = t, state, zeros, zeros, zeros.copy()
    tl.phase = np.zeros(len(t))
    assert one(rec, "bend_angle", target_rad=math.radians(10)).passed
    rec.tail.true_rad[rec.t_s >= end - 0.5] = math.radians(3.0)  # the stage left bent
    fails(one(rec, "bend_angle", target_rad=math.radians(10)), "not back at 0")


# -- the controller's heartbeat -------------------------------------------------------------------


def _heartbeats(rec: RunRecord) -> RunRecord:
    """Heartbeats every 100 ms saying what the timeline says."""
    from bench.protocol import NodeState

    rec = _copy(rec)
    tl = rec.timeline
    t = np.arange(float(tl.t_s[0]) + 0.003, float(tl.t_s[-1]), 0.1)
    i = np.searchsorted(tl.t_s, t, side="right") - 1
    ns = np.where(tl.state[i] == int(State.BOOT), int(NodeState.BOOT), int(NodeState.OPERATIONAL))
    rec.controller_heartbeat = np.column_stack([t, ns, tl.fault[i]]).astype(float)
    return rec


def test_heartbeat_agrees_with_the_state_or_fails_naming_the_field(base: RunRecord) -> None:
    from bench.protocol import NodeState

    good = _heartbeats(base)
    r = one(good, "heartbeat")
    assert r.passed and "agree with Controller_State" in r.message, r.message
    masked = _copy(good)  # a fault code truncated to its low bits (e2e 6 -> 0 with & 0x8, say)
    masked.timeline.fault[masked.timeline.t_s >= 3.0] = int(FaultCode.E2E)
    masked.controller_heartbeat[masked.controller_heartbeat[:, 0] >= 3.0, 2] = 0
    fails(one(masked, "heartbeat"), "FaultCode none while Controller_State says fault e2e")
    booting = _copy(good)
    booting.controller_heartbeat[5:, 1] = int(NodeState.BOOT)
    fails(one(booting, "heartbeat"), "NodeState boot while the controller is")

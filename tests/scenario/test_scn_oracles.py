"""Every oracle passes a good synthetic run and fails a faulty one with a message that says why.

The records come from the real kinematics (:mod:`scn_synth`): the crawl plan as prediction, the
plan plus noise as measurement, fk of it as the grip.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from scn_synth import (
    START_S,
    all_frames,
    bend_record,
    check,
    crawl_record,
    stopping_record,
)

from bench.device.model import JointRanges, Range
from bench.kinematics import fk
from bench.protocol import FaultCode, Mode, State
from bench.scenario import load_scenario
from bench.scenario import oracles as O
from bench.scenario.record import (
    BUS_FAULT_END,
    BUS_FAULT_START,
    Event,
    RecordBuilder,
    Rejection,
    RunRecord,
)
from bench.scenario.steps.inject import BusFault

ROOT = Path(__file__).resolve().parents[2]
DEG = math.pi / 180.0


@pytest.fixture(scope="module")
def sync() -> RunRecord:
    return crawl_record(repetitions=2)[0]


@pytest.fixture(scope="module")
def alternating() -> RunRecord:
    return crawl_record(alternating=True)[0]


def judge(rec: RunRecord, kind: str, **params: object):  # noqa: ANN201
    """The check's result; of a per-side check, the first failing side (else the first)."""
    results = O.judge_check(rec, check(kind, **params))
    return next((r for r in results if not r.passed), results[0])


def assert_fails(result, *fragments: str) -> None:  # noqa: ANN001
    assert not result.passed, result.describe()
    for f in fragments:
        assert f in result.message, result.message
    assert result.line == 42


# -- the shipped scenario on a good run ------------------------------------------------------


def test_passive_sync_scenario_passes_a_good_run(sync: RunRecord) -> None:
    (scenario,) = load_scenario(ROOT / "scenarios" / "passive_sync.yaml")
    results = O.judge(sync, scenario)
    names = [r.name for r in results]
    for c in scenario.checks:
        if not c.implicit:  # per-side checks answer once per side
            assert any(n == c.name or n.startswith(c.name + ".") for n in names), c.name
    bad = [r.describe() for r in results if not r.passed]
    assert not bad, bad
    assert all(r.line is not None for r in results)


def test_every_schema_check_kind_has_an_oracle() -> None:
    import json

    schema = json.loads((ROOT / "bench" / "schemas" / "scenario.schema.json").read_text())
    kinds = set(schema["$defs"]["check"]["properties"])
    assert kinds == set(O.load_all())


def test_unknown_kind_and_a_crashing_oracle_fail_without_raising(sync: RunRecord) -> None:
    (r,) = O.judge_check(sync, check("no_such_check"))
    assert not r.passed and "no oracle" in r.message
    r = judge(sync, "jtraj_case")  # qa_rad missing: the oracle raises inside
    assert not r.passed and "the oracle failed" in r.message


# -- kinematic consistency -------------------------------------------------------------------


def test_scaled_joint_signal_breaks_tracking_ik_and_fk() -> None:
    rec, _ = crawl_record(q_scale=1.1)
    # q_meas scaled, the grip where the scaled arm puts it: the arm is consistent, the plan not
    r = judge(rec, "tracking", max_rad=1.0 * DEG, side="both")
    assert_fails(r, "tracking.", "deg", "> limit 1 deg", "at t=")
    good, _ = crawl_record()
    # a joint signal scaled 1.1 against the true grip: IK and FK disagree with the measurement
    for s_bad, s_good in zip(rec.sides.values(), good.sides.values(), strict=True):
        s_bad.handle_pose[:] = s_good.handle_pose
    r = judge(rec, "ik_consistency", max_rad=3.0 * DEG, side="both")
    assert_fails(r, "max |q_ik - q_meas|", "> limit 3 deg")
    assert r.value is not None and r.value > 3.0
    r = judge(rec, "fk", max_m=0.002, side="left")
    assert_fails(r, "fk.left", "mm", "> limit 2 mm")


def test_good_run_kinematics_pass_with_values(sync: RunRecord) -> None:
    r = judge(sync, "ik_consistency", max_rad=3.0 * DEG, side="left")
    assert r.passed and r.value is not None and r.value < 0.2 and r.unit == "deg"
    assert "ik_consistency.left" in r.message
    r = judge(sync, "fk", max_m=0.002, side="both")
    assert r.passed and r.value is not None and r.value < 0.5


def test_tracking_needs_predictions(sync: RunRecord) -> None:
    rec = RunRecord.__new__(RunRecord)
    rec.__dict__.update(sync.__dict__)
    rec.sides = {
        k: type(v)(**{**v.__dict__, "predicted": np.zeros_like(v.predicted)})
        for k, v in sync.sides.items()
    }
    r = judge(rec, "tracking", max_rad=DEG, side="both")
    assert_fails(r, "no samples to compare", "no crawl session was predicted")
    assert r.verdict == "not judged"


# -- timing ----------------------------------------------------------------------------------


def test_phase_sync_when_alternating_was_asked() -> None:
    rec, _ = crawl_record(alternating=True, measured_alternating=False)
    r = judge(rec, "phase", expected_rad=math.pi, tol_rad=2 * DEG)
    assert_fails(r, "in phase (synchronous)", "expected 180 +/- 2 deg (alternating)")


def test_phase_alternating_passes(alternating: RunRecord) -> None:
    r = judge(alternating, "phase", expected_rad=math.pi, tol_rad=2 * DEG)
    assert r.passed, r.message
    assert "anti-phase" in r.message
    r = judge(alternating, "phase", expected_rad=0.0, tol_rad=2 * DEG)
    assert_fails(r, "anti-phase", "expected 0 +/- 2 deg (synchronous)")


def test_period_too_fast() -> None:
    rec, _ = crawl_record(measured_speed=1.1)
    r = judge(rec, "period", expected_s=24.0, tol_s=0.1)
    assert_fails(r, "period (left shoulder): 21.", "expected 24 +/- 0.1 s")
    good, _ = crawl_record()
    assert judge(good, "period", expected_s=24.0, tol_s=0.05).passed


def test_cycle_count(sync: RunRecord) -> None:
    assert judge(sync, "cycle_count", expected=2).passed
    r = judge(sync, "cycle_count", expected=3)
    assert_fails(r, "reported 2 completed cycle(s), expected 3")


# -- limits ----------------------------------------------------------------------------------


def test_range_of_motion_drives_past_the_rom() -> None:
    rom = JointRanges(Range(60 * DEG, 130 * DEG), Range(35 * DEG, 85 * DEG), Range(0, 45 * DEG))
    rec, _ = crawl_record(rom=rom)
    assert judge(rec, "range_of_motion").passed
    # the firmware ignores the ROM: the measured shoulder swings 10 deg further
    s = rec.sides["right"]
    s.q_meas_rad[:, 0] = s.q_meas_rad[:, 0] + 10 * DEG * np.sign(s.q_meas_rad[:, 0] - 95 * DEG)
    r = judge(rec, "range_of_motion")
    assert_fails(r, "right shoulder", "outside [60.0, 130.0] deg", "> tolerance 0.5 deg")
    assert r.value is not None and 3.5 < r.value < 4.5
    r = judge(rec, "range_of_motion", tol_rad=5 * DEG)
    assert r.passed


def test_velocity_limit() -> None:
    rec, _ = crawl_record()
    assert judge(rec, "velocity_limit").passed
    s = rec.sides["left"]
    k = int(np.searchsorted(rec.t_s, 5.0))
    s.q_meas_rad[k:, 1] += 3 * DEG  # a 3 deg jump of the elbow in one sample
    r = judge(rec, "velocity_limit", max_pct=110.0)
    assert_fails(r, "left elbow", "deg/s", "> 110%")


def test_velocity_limit_without_a_limit_fails() -> None:
    rec, _ = crawl_record()
    rec.limits.joint_velocity_limit_rad_s[:] = np.nan
    rec.limits.tail_velocity_limit_rad_s = math.nan
    r = judge(rec, "velocity_limit")
    assert_fails(r, "no joint or stage speed to judge")
    assert not r.judged


# -- tail stage ------------------------------------------------------------------------------


def test_bend_angle_reached_and_short() -> None:
    good = bend_record()
    r = judge(good, "bend_angle", target_rad=10 * DEG, tol_rad=0.5 * DEG)
    assert r.passed, r.message
    assert "2 hold(s)" in r.message
    short = bend_record(held_rad=8 * DEG)
    r = judge(short, "bend_angle", target_rad=10 * DEG, tol_rad=0.5 * DEG)
    assert_fails(r, "worst hold", "8.000 deg", "target 10 +/- 0.5 deg")


def test_lost_steps() -> None:
    assert judge(bend_record(), "lost_steps", max_steps=0).passed
    r = judge(bend_record(lost_steps=4.0), "lost_steps", max_steps=0)
    assert_fails(r, "lost_steps: 4 step(s)", "limit 0")
    # inside the compliance band of a stepper that did not slip
    assert judge(bend_record(lost_steps=0.6), "lost_steps", max_steps=0).passed


# -- reactions -------------------------------------------------------------------------------


def test_reaction_results_are_each_of_the_events_requirements() -> None:
    rec = stopping_record("estop_press", 5.0, stop="disable", stop_delay_s=0.02)
    results = O.judge_check(rec, check("reaction", event="estop"))
    by = {r.name: r for r in results}
    assert set(by) == {"reaction.disable", "reaction.report", "reaction.still"}
    assert by["reaction.disable"].requirements == ("REQ-SAFE-001",)
    assert by["reaction.still"].requirements == ("REQ-SAFE-003",)
    assert all(r.passed and r.unit == "ms" and r.t_s == 5.0 for r in results), results


# -- the bus ---------------------------------------------------------------------------------


def test_cycle_times_too_slow(sync: RunRecord) -> None:
    assert judge(sync, "cycle_times", tol_pct=10).passed
    rec, _ = crawl_record()
    rec.frames = all_frames(rec, float(rec.t_s[-1]), slow={"LeftHandleX_Setpoint": 0.006})
    r = judge(rec, "cycle_times", tol_pct=10)
    assert_fails(r, "LeftHandleX_Setpoint", "6.00 ms", "+20.0%", "limit +/-10%")


def test_cycle_times_fail_a_cyclic_message_not_sent_from_the_start() -> None:
    """A reply nobody asked for yet is still cyclic: its first frame within a cycle of the
    controller's first frame, not at the first command."""
    rec, _ = crawl_record()
    rec.frames = all_frames(rec, float(rec.t_s[-1]))
    assert judge(rec, "cycle_times").passed
    name = "Controller_CommandReply"
    t = rec.frames[name]
    rec.frames[name] = t[t >= 0.99]  # silent until START (t=0.99 s), then on its cycle
    r = judge(rec, "cycle_times")
    assert_fails(r, "first sent more than a cycle after the controller's first frame",
                 f"{name} at t=1.0")  # fmt: skip
    assert r.value is None


def test_cycle_means_fail_a_timer_one_control_period_long(sync: RunRecord) -> None:
    """105 ms for a 100 ms heartbeat: every interval within cycle_times' 10 %, the mean not."""
    assert judge(sync, "cycle_means").passed
    rec, _ = crawl_record()
    rec.frames = all_frames(rec, float(rec.t_s[-1]), slow={"Controller_Heartbeat": 0.105})
    assert judge(rec, "cycle_times").passed
    r = judge(rec, "cycle_means")
    assert_fails(r, "worst Controller_Heartbeat", "105.000 ms vs its 100 ms cycle", "+5.000%",
                 "limit +/-0.1%")  # fmt: skip
    # a timer 0.05 % fast (a crystal's 500 ppm) is inside the limit; 0.2 % is not
    rec.frames = all_frames(rec, float(rec.t_s[-1]), slow={"Controller_Heartbeat": 0.09995})
    assert judge(rec, "cycle_means").passed
    rec.frames = all_frames(rec, float(rec.t_s[-1]), slow={"Controller_Heartbeat": 0.0998})
    assert_fails(judge(rec, "cycle_means"), "Controller_Heartbeat 99.800 ms (-0.20%)")


def test_cycle_means_of_an_on_change_message_leave_out_the_changes() -> None:
    """Controller_CommandReply also goes out at once on a command: those frames split intervals
    (not regular, not in the mean), and a mean shorter than the cycle is no fault."""
    rec, _ = crawl_record()
    name = "Controller_CommandReply"
    assert rec.send_type.get(name) == "CyclicAndOnChange", rec.send_type.get(name)
    rec.frames = all_frames(rec, float(rec.t_s[-1]))
    t = rec.frames[name]
    rec.frames[name] = np.sort(np.r_[t, t[5:40:7] + 0.03])  # a command answered 30 ms after
    assert judge(rec, "cycle_times").passed and judge(rec, "cycle_means").passed
    rec.frames[name] = np.arange(0.0, float(rec.t_s[-1]), 0.1 * 1.05) + 1e-4
    assert_fails(judge(rec, "cycle_means"), "Controller_CommandReply 105.000 ms (+5.00%)")


def test_cycle_means_on_the_wall_clock_allow_the_stamping_once_per_run(sync: RunRecord) -> None:
    """On the wall clock each frame may be off the firmware's schedule (its host, the bench's
    stamps); a mean over a run of consecutive intervals is its span, so that counts once per
    run, not per interval: a late frame passes, a heartbeat timer 5 % long still fails."""
    import copy

    rec = copy.deepcopy(sync)
    rec.clock = "realtime"
    rec.lag_t_s = np.arange(1, 201) * 0.01
    rec.lag_s = np.full(200, 0.002)  # 5 ms allowed per interval (2 x 2 ms + the 1 ms poll)
    t = rec.frames["Controller_State"].copy()
    t[len(t) // 2] += 0.004  # one frame stamped 4 ms late: two intervals 20 % off, span intact
    rec.frames["Controller_State"] = t
    r = judge(rec, "cycle_means")
    assert r.passed, r.message
    assert "a run of consecutive intervals may end 10% of a cycle" in r.message
    rec.frames = all_frames(rec, float(rec.t_s[-1]), slow={"Controller_Heartbeat": 0.105})
    assert_fails(judge(rec, "cycle_means"), "Controller_Heartbeat 105.000 ms (+5.00%)")


def test_cycle_times_ignore_a_silence_window_and_miss_a_controller_message() -> None:
    rec, _ = crawl_record()
    f = rec.frames["LeftHandleX_Status"]
    rec.frames["LeftHandleX_Status"] = f[(f < 5.0) | (f > 6.0)]
    assert not judge(rec, "cycle_times", tol_pct=10).passed
    rec.events += [
        Event(5.0, BUS_FAULT_START, "", {"fault": "silence", "node": "LeftHandleX"}),
        Event(6.0, BUS_FAULT_END, "", {"fault": "silence", "node": "LeftHandleX"}),
    ]
    rec.events.sort(key=lambda e: e.t_s)
    assert judge(rec, "cycle_times", tol_pct=10).passed
    del rec.frames["Controller_State"]
    r = judge(rec, "cycle_times", tol_pct=10)
    assert_fails(r, "never received (sent by the controller): Controller_State")
    # the failure is the missing message: no near-zero deviation of the others as its value
    assert r.value is None and not r.describe().startswith("cycle_times: 0")


def test_e2e_stale_counters_and_wrong_crc() -> None:
    rec, _ = crawl_record()
    assert judge(rec, "e2e").passed
    rec.rejections = [
        Rejection(3.0 + 0.005 * i, "counter_repeated", "LeftHandleX_Setpoint") for i in range(5)
    ] + [Rejection(7.0, "crc", "Controller_State")]
    r = judge(rec, "e2e")
    assert_fails(
        r,
        "6 frame(s) failed the E2E check",
        "LeftHandleX_Setpoint counter_repeated x5",
        "Controller_State crc x1",
    )
    assert r.value == 6


def test_e2e_injected_fault_must_be_caught() -> None:
    rec, _ = crawl_record()
    b = RecordBuilder(rec.arm)
    b.bus_fault(5.0, BusFault("corrupt", message="LeftHandleX_Status", for_s=0.2))
    rec.events = b.finalise().events
    r = judge(rec, "e2e")
    assert_fails(
        r,
        "injected corrupt LeftHandleX_Status (tx) at t=5.000 s not caught",
        "never reported fault e2e (last fault none)",
    )
    # caught at the bench side: rejections inside the window are expected, and enough
    rec.rejections = [Rejection(5.1, "crc", "LeftHandleX_Status")]
    assert judge(rec, "e2e").passed
    rec.rejections = []
    tl = rec.timeline
    tl.state[tl.t_s >= 5.05] = State.FAULT
    tl.fault[tl.t_s >= 5.05] = FaultCode.E2E
    assert judge(rec, "e2e").passed


def test_bus_load(sync: RunRecord) -> None:
    assert judge(sync, "bus_load", max_pct=40).passed
    rec, _ = crawl_record()
    rec.bus_load_pct[10] = 55.0
    assert_fails(judge(rec, "bus_load", max_pct=40), "peak 55.0%", "> limit 40%")


def test_final_state(sync: RunRecord) -> None:
    assert judge(sync, "final_state", state=State.READY, fault=FaultCode.NONE).passed
    r = judge(sync, "final_state", state=State.FAULT, fault=FaultCode.E2E)
    assert_fails(r, "state ready, expected fault", "fault none, expected e2e")


def test_jtraj_case_paper_and_a_broken_jtraj(monkeypatch: pytest.MonkeyPatch) -> None:
    (scenario,) = load_scenario(ROOT / "scenarios" / "paper_validation.yaml")
    c = next(c for c in scenario.checks if c.kind == "jtraj_case")
    rec, _ = crawl_record(speed=2.0)
    (r,) = O.judge_check(rec, c)
    assert r.passed, r.message
    assert "21 samples over 2 s" in r.message

    def cubic(q0, q1, t):  # noqa: ANN001, ANN202 - a cubic: nonzero boundary acceleration
        s = np.asarray(t)[:, None] / np.max(t)
        q = q0 + (q1 - q0) * (3 * s**2 - 2 * s**3)
        qd = (q1 - q0) * (6 * s - 6 * s**2) / np.max(t)
        qdd = (q1 - q0) * (6 - 12 * s) / np.max(t) ** 2
        return q, qd, qdd

    from bench.scenario.oracles import kinematic

    monkeypatch.setattr(kinematic, "jtraj", cubic)
    (r,) = O.judge_check(rec, c)
    assert not r.passed
    assert "differs from the quintic" in r.message and "boundary acceleration" in r.message


# -- the record's files ----------------------------------------------------------------------


def test_save_load_rejudges_the_same(tmp_path: Path, alternating: RunRecord) -> None:
    rec = alternating
    rec.events.append(Event(3.0, BUS_FAULT_START, "x", {"fault": "drop", "message": None}))
    npz, js = rec.save(tmp_path / "run")
    assert npz.suffix == ".npz" and js.suffix == ".json"
    back = RunRecord.load(tmp_path / "run.json")
    assert back.arm == rec.arm
    for name in ("left", "right"):
        np.testing.assert_array_equal(back.sides[name].q_meas_rad, rec.sides[name].q_meas_rad)
        np.testing.assert_array_equal(back.sides[name].predicted, rec.sides[name].predicted)
    assert back.frames.keys() == rec.frames.keys()
    assert back.events == rec.events
    checks = [
        check("phase", expected_rad=math.pi, tol_rad=2 * DEG),
        check("cycle_times", tol_pct=10),
        check("range_of_motion", tol_rad=0.0),
    ]
    assert [O.judge_check(back, c) for c in checks] == [O.judge_check(rec, c) for c in checks]
    rec.events.pop()


def test_builder_rx_frames_timeline_and_refusals() -> None:
    from bench.canbus.codec import Decoded
    from bench.canbus.port import RxFrame

    rec, _ = crawl_record()
    b = RecordBuilder(rec.arm)
    for i in range(3):
        vals = {"State": 4, "Mode": 1, "FaultCode": 0, "CycleCount": i, "Phase": 0.5}
        b.rx(RxFrame(None, 0.02 * i, Decoded("Controller_State", vals, i), name="Controller_State"))  # type: ignore[arg-type]
    boot = {"Command": 0, "Accepted": 0, "Reason": 0, "Sequence": 0}  # no command yet
    b.rx(RxFrame(None, 0.0, Decoded("Controller_CommandReply", boot, 0)))  # type: ignore[arg-type]
    reply = {"Command": 4, "Accepted": 0, "Reason": 2, "Sequence": 7}
    for k in range(3):  # the reply repeats every 100 ms: one refusal
        b.rx(RxFrame(None, 0.1 * k, Decoded("Controller_CommandReply", reply, k)))  # type: ignore[arg-type]
    b.rx(RxFrame(None, 0.3, None, kind="crc", name="LeftHandleX_Setpoint"))  # type: ignore[arg-type]
    b.sample(0.0)
    out = b.finalise()
    assert list(out.timeline.state) == [State.RUNNING] * 3
    assert list(out.timeline.cycle_count) == [0, 1, 2]
    assert out.timeline.mode[0] == Mode.PASSIVE_SYNC
    assert len(out.refusals) == 1 and out.refusals[0].reason == 2
    assert out.rejections == [Rejection(0.3, "crc", "LeftHandleX_Setpoint")]
    assert len(out.frames["Controller_State"]) == 3
    assert out.cycle_s["LeftHandleX_Setpoint"] == pytest.approx(0.005)
    assert out.send_type["Hmi_SessionCommand"] == "CyclicAndOnChange"


def test_builder_prediction_window_and_events() -> None:
    rec, plan = crawl_record()
    assert rec.sides["left"].predicted[rec.t_s >= START_S + 0.01].any()
    assert not rec.sides["left"].predicted[rec.t_s < START_S - 0.01].any()
    b = RecordBuilder(rec.arm)
    with pytest.raises(ValueError, match="unknown event kind"):
        b.event(1.0, "meteor")
    b.heartbeat_loss(2.0, "HMI", 1.0)
    b.sample(0.0)
    b.sample(1.0)
    with pytest.raises(ValueError, match="not after"):
        b.sample(1.0)
    ev = b.finalise().events
    assert [e.kind for e in ev] == ["heartbeat_loss_start", "heartbeat_loss_end"]
    assert ev[1].t_s == 3.0


def test_timeseries_for_the_plots_and_sample_from_truth(alternating: RunRecord) -> None:
    from bench.plant.truth import ArmTruth
    from bench.scenario.record import SideSample

    ts = alternating.timeseries()
    left = ts.sides["left"]
    assert left.joints_measured_rad.shape == (len(alternating), 3)
    assert np.isnan(left.joints_predicted_rad[0]).all()  # before START
    assert np.isfinite(left.handle_predicted_m[-200]).all()
    truth = ArmTruth((1.0, 0.5, 0.2), 0.0, 0.0, (0.6, 0.3, 1.7), (0, 0, 0), (0, 0))
    s = SideSample.from_truth(truth, handle_force_N=12.0)
    assert s.q_meas_rad == (1.0, 0.5, 0.2) and s.handle_pose == (0.6, 0.3, 1.7)


def test_range_of_motion_judges_only_where_the_machine_moves_the_arm() -> None:
    rec, _ = crawl_record(tail_s=2.0)
    s = rec.sides["left"]
    after = rec.t_s > rec.t_s[-1] - 1.0  # READY after the session: the arm is not driven
    s.q_meas_rad[after, 1] = 100 * DEG
    assert judge(rec, "range_of_motion", tol_rad=0.0).passed
    tl = rec.timeline
    tl.state[tl.t_s > rec.t_s[-1] - 1.5] = State.SETUP  # now the machine moves it
    r = judge(rec, "range_of_motion", tol_rad=0.0)
    assert_fails(r, "left elbow 100.00 deg", "10.00 deg outside [30.0, 90.0] deg")


def test_velocity_limit_ignores_an_unpowered_arm() -> None:
    rec, _ = crawl_record()
    s = rec.sides["left"]
    k = int(np.searchsorted(rec.t_s, 5.0))
    s.q_meas_rad[k:, 1] += 3 * DEG
    s.drives_enabled[k - 10 : k + 10] = False  # the e-stop cut the power: the arm dropped
    assert judge(rec, "velocity_limit", tol_pct=10.0).passed


def test_phase_and_period_skip_an_approach_move_before_the_plan() -> None:
    rec, _ = crawl_record(alternating=True, speed=2.0, tail_s=0.0)
    # the controller was RUNNING from START_S but approached the start poses until t=4 s, and
    # the runner predicts from there: the right handle's approach is no crawl
    early = rec.t_s < 4.0
    right = rec.sides["right"]
    moved = early & (rec.t_s >= 3.0)
    right.q_meas_rad[moved, 0] += 20 * DEG
    right.handle_pose[moved] = fk(rec.arm, right.q_meas_rad[moved])  # the machine's motion
    for s in rec.sides.values():
        s.predicted[early] = False
    r = judge(rec, "phase", expected_rad=math.pi, tol_rad=2 * DEG)
    assert r.passed, r.message
    for s in rec.sides.values():  # without the prediction the approach counts: phase is off
        s.predicted[:] = False
    assert not judge(rec, "phase", expected_rad=math.pi, tol_rad=2 * DEG).passed


def test_the_shipped_scenario_schema_is_the_one_the_kinds_generate() -> None:
    from bench.scenario import schema

    assert schema.main(["--check"]) == 0, "stale: run python -m bench.scenario.schema"

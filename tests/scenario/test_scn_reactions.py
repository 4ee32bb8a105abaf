"""The safety reactions judge what the firmware commanded and reported, not only what the
machine did: each fails on a synthetic run where the firmware is slow, mute or wrong."""

from __future__ import annotations

import numpy as np
import pytest
from scn_synth import check, stopping_record

from bench.protocol import FaultCode, State
from bench.report.results import CheckResult
from bench.scenario import oracles as O
from bench.scenario.record import RunRecord


def _results(rec: RunRecord, event: str) -> dict[str, CheckResult]:
    got = O.judge_check(rec, check("reaction", event=event))
    return {r.name.removeprefix("reaction."): r for r in got}


def test_estop_a_prompt_firmware_passes_every_part() -> None:
    r = _results(stopping_record("estop_press", 5.0, stop="disable", stop_delay_s=0.02), "estop")
    assert all(x.passed for x in r.values()), [x.message for x in r.values()]
    assert 19 <= (r["disable"].value or 0) <= 21


def test_estop_a_slow_disable_fails_against_req_safe_001() -> None:
    r = _results(stopping_record("estop_press", 5.0, stop="disable", stop_delay_s=0.04), "estop")
    assert not r["disable"].passed
    assert "commanded off 40 ms after the e-stop at t=5.000 s > limit 30 ms" in r["disable"].message


def test_estop_ignored_fails_disable_report_and_still() -> None:
    r = _results(stopping_record("estop_press", 5.0, stop="ignore"), "estop")
    for part in ("disable", "report"):
        assert not r[part].passed and "never happened" in r[part].message, r[part].message
    # the handles stop only at the session's natural end, 45 s later
    assert not r["still"].passed and "> limit 100 ms" in r["still"].message


def test_estop_power_cut_alone_is_not_the_firmware_reacting() -> None:
    """The STO stops the machine whatever the firmware does: a firmware that keeps commanding
    enabled drives and never reports the e-stop fails, though the handles are still."""
    rec = stopping_record("estop_press", 5.0, stop="disable", stop_delay_s=0.01, commands_off=False)
    rec.timeline.state[rec.timeline.t_s >= 5.0] = State.RUNNING
    r = _results(rec, "estop")
    assert r["still"].passed
    assert not r["disable"].passed and "commanded off never happened" in r["disable"].message
    assert not r["report"].passed and "estop_latched (fault estop) reported never" in (
        r["report"].message
    )


def test_estop_reported_with_the_wrong_fault_code_fails() -> None:
    rec = stopping_record("estop_press", 5.0, stop="disable", fault=int(FaultCode.DRIVE_FAULT))
    assert not _results(rec, "estop")["report"].passed


def test_heartbeat_loss_timed_from_the_last_heartbeat() -> None:
    # the last HMI heartbeat went out at t=5.0; a 0.3 s watchdog reports 300 ms later
    good = stopping_record("heartbeat_loss_start", 5.0, stop="ramp", stop_delay_s=0.3,
                           fault=int(FaultCode.HMI_HEARTBEAT))  # fmt: skip
    r = _results(good, "heartbeat_loss")
    assert r["detect"].passed and r["detect"].requirements == ("REQ-SAFE-004",), r["detect"].message
    assert r["stop"].passed, r["stop"].message
    slow = stopping_record("heartbeat_loss_start", 5.0, stop="ramp", stop_delay_s=0.4,
                           fault=int(FaultCode.HMI_HEARTBEAT))  # fmt: skip
    assert not _results(slow, "heartbeat_loss")["detect"].passed


def test_heartbeat_loss_ending_in_the_wrong_fault_fails() -> None:
    rec = stopping_record("heartbeat_loss_start", 5.0, stop="ramp", stop_delay_s=0.3,
                          fault=int(FaultCode.DRIVE_HEARTBEAT))  # fmt: skip
    d = _results(rec, "heartbeat_loss")["detect"]
    assert not d.passed and "expected hmi_heartbeat" in d.message


def test_heartbeat_loss_ignored_fails() -> None:
    r = _results(stopping_record("heartbeat_loss_start", 5.0, stop="ignore"), "heartbeat_loss")
    # the only stop is the session's natural end, 44 s later, and it ends in ready, not fault
    d = r["detect"]
    assert not d.passed and "> limit 330 ms" in d.message and "never reported fault" in d.message


def test_a_stop_reported_while_the_handles_keep_moving_fails_req_safe_010() -> None:
    rec = stopping_record("heartbeat_loss_start", 5.0, stop="ignore")
    tl = rec.timeline
    tl.state[(tl.t_s >= 5.1) & (tl.state == State.RUNNING)] = State.STOPPING
    r = _results(rec, "heartbeat_loss")
    assert not r["stop"].passed and r["stop"].requirements == ("REQ-SAFE-010",)


def test_force_cap_event_found_from_the_forces() -> None:
    rec = stopping_record("force_cap_exceeded", 5.0, stop="ramp", stop_delay_s=0.01,
                          fault=int(FaultCode.FORCE_CAP))  # fmt: skip
    rec.events.clear()
    k = int(np.searchsorted(rec.t_s, 5.0))
    rec.sides["right"].handle_force_N[k : k + 100] = 300.0
    r = _results(rec, "force_cap")
    assert r["detect"].passed and r["stop"].passed, [x.message for x in r.values()]
    late = stopping_record("force_cap_exceeded", 5.0, stop="ramp", stop_delay_s=0.06,
                           fault=int(FaultCode.FORCE_CAP))  # fmt: skip
    assert not _results(late, "force_cap")["detect"].passed


def test_no_event_is_not_judged_and_never_passes() -> None:
    rec = stopping_record("estop_press", 5.0, stop="ignore")
    rec.events.clear()
    (r,) = O.judge_check(rec, check("reaction", event="drive_fault"))
    assert not r.passed and not r.judged and r.verdict == "not judged"


@pytest.mark.parametrize("state", [State.FAULT, State.ESTOP_LATCHED])
def test_drives_disabled_in_fault_and_estop(state: State) -> None:
    rec = stopping_record("estop_press", 5.0, stop="disable", stop_delay_s=0.02)
    rec.timeline.state[rec.timeline.t_s >= 5.02] = state
    (good,) = O.judge_check(rec, check("drives_disabled"))
    assert good.passed, good.message
    bad = stopping_record("estop_press", 5.0, stop="disable", commands_off=False)
    bad.timeline.state[bad.timeline.t_s >= 5.02] = state
    (r,) = O.judge_check(bad, check("drives_disabled"))
    assert not r.passed and "not off while in fault/e-stop" in r.message and r.unit == "frames"


# -- isolated end-to-end errors (REQ-SAFE-009: fewer than three in a row are no fault) ----------


def _isolated(kind: str, every: int, fault_at: float | None) -> RunRecord:
    from bench.scenario.record import BUS_FAULT_END, BUS_FAULT_START, Event

    rec = stopping_record("bus_fault_start", 5.0, stop="ignore")
    info = {"fault": kind, "message": "LeftHandleX_Status", "node": None, "direction": "tx",
            "every": every, "group": "status", "device": "left.handle_x"}  # fmt: skip
    rec.events[-1] = Event(5.0, BUS_FAULT_START, f"{kind} LeftHandleX_Status", info)
    rec.events.append(Event(6.0, BUS_FAULT_END, f"{kind} LeftHandleX_Status ends", info))
    rec.frames_tx["LeftHandleX_Status"] = np.arange(0.0, 20.0, 0.005) + 2e-4
    if fault_at is not None:
        tl = rec.timeline
        tl.state[tl.t_s >= fault_at] = State.FAULT
        tl.fault[tl.t_s >= fault_at] = int(FaultCode.E2E)
    return rec


def test_isolated_bad_frames_tolerated_pass() -> None:
    [r] = O.judge_check(_isolated("corrupt", 2, None), check("reaction", event="bus_fault"))
    assert r.passed and "every 2nd, about 100)" in r.message and "tolerated" in r.message, r.message
    assert r.requirements == ("REQ-SAFE-009",)


@pytest.mark.parametrize(("kind", "every"), [("corrupt", 2), ("bad_crc", 3), ("freeze_counter", 3)])
def test_a_fault_on_isolated_bad_frames_fails(kind: str, every: int) -> None:
    [r] = O.judge_check(_isolated(kind, every, 5.02), check("reaction", event="bus_fault"))
    assert not r.passed and r.t_s == pytest.approx(5.02, abs=0.011), r.message
    assert "reported fault e2e at t=5.0" in r.message and f"every {every}" in r.message
    assert "fewer than three bad frames in a row must be dropped without a fault" in r.message


def test_a_frozen_counter_every_second_frame_is_three_in_a_row() -> None:
    """Every 2nd frame frozen: stale, jump back, stale: a fault is required, timed from the 5th
    frame of the window (its first frozen frame keeps a valid counter)."""
    from bench.scenario.oracles.safety import _third_bad

    assert [_third_bad("corrupt", 1), _third_bad("freeze_counter", 1)] == [3, 4]
    assert _third_bad("freeze_counter", 2) == 5
    r = _results(_isolated("freeze_counter", 2, None), "bus_fault")
    assert not any(x.passed for x in r.values()), [x.message for x in r.values()]
    assert any("the third bad LeftHandleX_Status" in x.message for x in r.values())


def _tripped_at_5s(before_N: float, after_N: float | None) -> RunRecord:
    """A force_cap stop reported at 5.01 s with ``before_N`` on the right handle from 4.9 s,
    then ``after_N`` from 5.3 s (None: it stays at ``before_N``); sensor noise 0.2 N."""
    rec = stopping_record("force_cap_exceeded", 5.0, stop="ramp", stop_delay_s=0.01,
                          fault=int(FaultCode.FORCE_CAP))  # fmt: skip
    rec.events.clear()
    rec.limits.force_noise_N = 0.2
    tl = rec.timeline
    tl.fault[(tl.t_s >= 5.01) & (tl.state == State.STOPPING)] = int(FaultCode.FORCE_CAP)
    f = rec.sides["right"].handle_force_N
    f[rec.t_s >= 4.9] = before_N
    if after_N is not None:
        f[rec.t_s >= 5.3] = after_N
    return rec


def test_a_force_cap_stop_inside_the_noise_margin_is_in_time_under_it_a_false_trip() -> None:
    cap, margin = 200.0, 3.0 * 2.0**0.5 * 0.2
    near = _results(_tripped_at_5s(cap - 0.5, 300.0), "force_cap")["detect"]
    assert near.passed and "within the sensors' noise of the cap" in near.message, near.message
    low = _results(_tripped_at_5s(cap - margin - 1.0, 300.0), "force_cap")["detect"]
    assert not low.passed and "a false trip" in low.message, low.message
    assert low.requirements == ("REQ-SAFE-008",)
    never = O.judge_check(_tripped_at_5s(cap - 10.0, None), check("reaction", event="force_cap"))
    assert not never[0].passed and "a false trip" in never[0].message, never[0].message
    (quiet,) = O.judge_check(_tripped_at_5s(cap - 0.5, None), check("reaction", event="force_cap"))
    assert not quiet.passed and not quiet.judged, quiet.message
    assert "no force went 0.85 N past the cap" in quiet.message, quiet.message

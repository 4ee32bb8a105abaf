"""Every oracle can fail: deliberately faulty firmwares make scenarios fail, naming the check that
caught them; the reference firmware passes the same scenarios.

Each faulty firmware (``bench/controller/faulty.py``) is the reference with one realistic bug:
a deadline, one side only, one mode only, timing, a protocol detail, setup, bend, active mode or
command handling. The scenario of each case is a shipped one (``scenarios/``) where one catches
it, so the test also proves that the shipped suite does; a short one of ``runs/`` otherwise.
``bench faulty`` runs the whole table as a campaign. All but a few cases (:data:`IN_CI`) are
marked ``campaign`` and left out of CI's run (``-m "not realtime and not campaign"``);
``python -m pytest -m campaign tests/scenario/test_scn_faulty.py`` runs them."""

from __future__ import annotations

from pathlib import Path

import pytest

from bench.controller.faulty import FAULTS
from bench.mutate.faulty import CAUGHT_BY
from bench.mutate.faulty import main as faulty_main
from bench.report.results import ScenarioResult
from bench.scenario import load_scenario
from bench.scenario.runner import run_scenario

ROOT = Path(__file__).resolve().parents[2]
RUNS = "tests/scenario/runs/"
SYNC, ALT = RUNS + "short_sync.yaml", RUNS + "short_alternating.yaml"

CASES = [
    # (faulty firmware, scenario, the check that must fail, a fragment of its message)
    ("ignores_estop", RUNS + "short_estop.yaml", "reaction.estop", "estop"),
    ("sync_for_alternating", ALT, "phase", "expected 180"),
    ("past_rom", ALT, "range_of_motion", "outside"),
    ("stale_counter", SYNC, "e2e", "counter"),
    ("wrong_crc", SYNC, "e2e", "crc"),
    ("wrong_scaling", SYNC, "tracking", "q_pred"),
    ("no_heartbeat", SYNC, "cycle_times", "Controller_Heartbeat"),
    # deadlines
    ("slow_hmi_watchdog", "scenarios/safety/hmi_heartbeat_sync.yaml", "reaction.heartbeat_loss",
     "after the last HMI heartbeat"),
    ("slow_node_watchdog", "scenarios/safety/node_heartbeat_sync.yaml",
     "reaction.heartbeat_loss", "heartbeat"),
    ("slow_status_watchdog", "scenarios/safety/status_loss_sync.yaml", "reaction.bus_fault",
     "_Status"),
    ("high_force_cap", "scenarios/force_cap.yaml", "reaction.force_cap", "cap 150 N"),
    ("slow_safety_stop", "scenarios/force_cap.yaml", "reaction.force_cap.stop", "still"),
    ("filtered_force", "scenarios/force_cap.yaml", "reaction.force_cap", "cap 150 N"),
    ("e2e_strict", "scenarios/e2e_isolated_errors.yaml", "reaction.bus_fault", "isolated"),
    ("e2e_lenient", "scenarios/safety/e2e_sync.yaml", "reaction.bus_fault", "fourth bad"),
    # timing and motion
    ("short_ramps", SYNC, "tracking", "q_pred"),
    ("slow_clock", "scenarios/passive_sync.yaml", "period", "expected 24"),
    ("speed_ignored", "scenarios/speed_scaling.yaml", "period", "expected"),
    ("extra_repetition", ALT, "tracking", "q_pred"),
    ("small_elbow", SYNC, "tracking", "elbow"),
    ("hard_stop", "scenarios/sessions_restart.yaml", "tracking", "q_pred"),
    ("right_side_lags", ALT, "phase", "behind the left"),
    ("slow_setpoints", SYNC, "cycle_times", "Setpoint"),
    ("hasty_approach", SYNC, "approach_limits", "in an approach move"),
    ("feedforward_sign_z", SYNC, "setpoint_feedforward", "handle_z VelocityFF"),
    ("no_force_plausibility", "scenarios/forearm_entered_too_long.yaml", "expect",
     "expected fault"),
    ("setup_speeds_ignored", "scenarios/resetup_targets.yaml", "range_of_motion", "wrist"),
    ("wrong_travel", "scenarios/start_outside_travel.yaml", "setpoint_limits", "travel"),
    ("bend_plan_kept", "scenarios/start_outside_travel.yaml", "expect", "expected running"),
    ("rom_ignored_in_sync", "scenarios/sessions_restart.yaml", "crawl_start",
     "never reached the session's start pose"),
    ("reply_only_after_command", "scenarios/command_refusals.yaml", "cycle_times",
     "first sent more than a cycle after the controller's first frame: Controller_CommandReply"),
    ("setup_waits_for_stuck_drive", "scenarios/drive_fault_persists.yaml", "expect",
     "fault"),
    # safety on one side or in one mode
    ("left_force_only", "scenarios/safety/force_cap_sync.yaml", "reaction.force_cap", "right"),
    ("drives_only_watchdog", "scenarios/safety/node_heartbeat_sync.yaml",
     "reaction.heartbeat_loss", "heartbeat"),
    ("left_drives_on_fault", RUNS + "short_estop.yaml", "reaction.estop.disable", "commanded off"),
    ("right_drive_fault_ignored", "scenarios/safety/drive_fault_sync.yaml",
     "reaction.drive_fault", "right"),
    ("phi_drive_fault_ignored", "scenarios/safety/drive_fault_alternating.yaml",
     "reaction.drive_fault", "left.handle_phi's FAULT status"),
    ("estop_keeps_stepper", "scenarios/safety/estop_bend.yaml", "reaction.estop.disable",
     "stepper"),
    ("estop_unlatches", "scenarios/estop_during_motion.yaml", "state_machine", "no accepted RESET"),
    ("reset_while_pressed", "scenarios/estop_during_motion.yaml", "reaction.estop.reset",
     "while the e-stop was pressed"),
    ("no_force_cap_in_active", "scenarios/safety/force_cap_active.yaml", "reaction.force_cap",
     "force cap"),
    ("hmi_watchdog_sync_only", "scenarios/safety/hmi_heartbeat_alternating.yaml",
     "reaction.heartbeat_loss", "HMI heartbeat"),
    # bend, active, setup
    ("short_bend", "scenarios/lateral_bend.yaml", "bend_angle", "target 10"),
    ("short_hold", "scenarios/lateral_bend.yaml", "bend_hold", "asked 5 s"),
    ("one_sided_bend", "scenarios/lateral_bend.yaml", "bend_hold", "hold"),
    ("bend_reversed", "scenarios/lateral_bend.yaml", "bend_angle", "target"),
    ("ignores_resistance", "scenarios/active_resistance.yaml", "active", "resistance level"),
    ("resistance_inverted", "scenarios/active_resistance.yaml", "active", "resistance level"),
    ("weak_dead_band", "scenarios/active.yaml", "active", "dead band"),
    ("loose_setup", "scenarios/setup_targets.yaml", "setup", "from its target 0.1749 m > 1 mm"),
    ("setup_ignores_fore_aft", "scenarios/setup_targets.yaml", "setup.axes", "support_fore_aft"),
    ("ready_early", "scenarios/active.yaml", "setup.start_pose", "start pose"),
    # one machine state only: the safety matrix's setup approach and ready
    ("estop_only_in_session", "scenarios/safety/estop_approach.yaml", "reaction.estop",
     "estop"),
    ("drive_fault_only_in_session", "scenarios/safety/drive_fault_ready.yaml",
     "reaction.drive_fault", "drive"),
    ("watchdogs_only_in_session", "scenarios/safety/hmi_heartbeat_approach.yaml",
     "reaction.heartbeat_loss", "heartbeat"),
    ("approach_stops_like_a_crawl", "scenarios/safety/force_cap_approach.yaml",
     "approach_limits", "setpoint acceleration"),
    ("active_left_force_twice", "scenarios/active_one_side.yaml", "active", "admittance"),
    ("force_cap_155", "scenarios/force_cap_slow.yaml", "reaction.force_cap", "ms after"),
    ("force_cap_140", "scenarios/force_cap_slow.yaml", "reaction.force_cap", "a false trip"),
    # protocol and commands
    ("no_cycle_reset", "scenarios/sessions_restart.yaml", "cycle_count", "counts 1, not 0"),
    ("wrong_reason", "scenarios/start_refusals.yaml", "expect", "expected not_set_up"),
    ("silent_refusal", "scenarios/start_refusals.yaml", "command_replies", "no reply"),
    ("start_without_mode", "scenarios/start_refusals.yaml", "expect", "expected bad_parameter"),
    ("stop_ignored_in_setup", "scenarios/start_refusals.yaml", "expect", "expected idle"),
    ("slow_reply", "scenarios/start_refusals.yaml", "command_replies", "ms"),
    ("reply_sequence_stuck", "scenarios/start_refusals.yaml", "command_replies",
     "got no reply naming it"),
    ("level_triggered", "scenarios/start_refusals.yaml", "command_replies",
     "answered more than once"),
    ("masked_heartbeat", "scenarios/force_cap.yaml", "heartbeat", "FaultCode none"),
    ("wrong_version", SYNC, "conformance", "announced protocol version 1.1.0"),
    ("wrong_phase", SYNC, "reported_phase", "Phase"),
    ("counter_skip", SYNC, "conformance", "counter"),
    ("slow_state_cycle", SYNC, "cycle_times", "Controller_State"),
    ("heartbeat_divider_off_by_one", SYNC, "cycle_means", "Controller_Heartbeat 105.000 ms"),
    ("reset_keeps_fault", "scenarios/estop_during_motion.yaml", "state_machine", "idle with fault"),
    ("reset_while_running", "scenarios/command_refusals.yaml", "expect",
     "no refusal seen (expected not_in_this_state)"),
    ("force_cap_per_axis", "scenarios/force_cap_diagonal.yaml", "reaction.force_cap",
     "after the force cap"),
    ("approach_stop_stalls", "scenarios/approach_stop.yaml", "setpoint_limits",
     "setpoint acceleration"),
    ("telemetry_sides_swapped", "scenarios/passive_alternating.yaml", "telemetry",
     "tracking error reported"),
    ("peak_force_not_reset", "scenarios/approach_stop.yaml", "telemetry", "peak force reported"),
]  # fmt: skip


#: the cases CI runs: one or more of each class on short scenarios; the rest are marked
#: ``campaign`` (``-m campaign`` runs them, as ``bench faulty`` does the whole table)
IN_CI = {
    "estop_only_in_session", "approach_stops_like_a_crawl", "force_cap_140",
    "ignores_estop", "sync_for_alternating", "stale_counter", "no_heartbeat",
    "slow_hmi_watchdog", "high_force_cap", "e2e_lenient", "left_force_only", "estop_unlatches",
    "right_drive_fault_ignored", "wrong_reason", "masked_heartbeat", "short_ramps",
    "right_side_lags", "approach_stop_stalls", "peak_force_not_reset",
    "heartbeat_divider_off_by_one", "reset_while_running", "feedforward_sign_z",
    "reply_only_after_command", "setup_waits_for_stuck_drive", "wrong_travel",
}  # fmt: skip


def _case(kind: str, *rest: str) -> object:
    marks = [] if kind in IN_CI else [pytest.mark.campaign]
    return pytest.param(kind, *rest, marks=marks, id=kind)


def _runs(path: str, firmware: str) -> list[ScenarioResult]:
    """Every item of the file until the first that fails."""
    out = []
    for scenario in load_scenario(ROOT / path):
        out.append(run_scenario(scenario, firmware=firmware))
        if not out[-1].passed:
            break
    return out


def test_every_faulty_firmware_has_a_case_and_a_catcher_in_the_shipped_suite() -> None:
    kinds = [c[0] for c in CASES]
    assert sorted(kinds) == sorted(FAULTS), set(kinds) ^ set(FAULTS)
    assert sorted(CAUGHT_BY) == sorted(FAULTS), set(CAUGHT_BY) ^ set(FAULTS)
    for kind, (path, _check) in CAUGHT_BY.items():
        assert path.startswith("scenarios/") and (ROOT / path).is_file(), (kind, path)


def _path_param(path: str) -> object:
    quick = any(c[1] == path and c[0] in IN_CI for c in CASES)
    return pytest.param(path, marks=[] if quick else [pytest.mark.campaign], id=path)


@pytest.mark.parametrize("path", [_path_param(p) for p in sorted({c[1] for c in CASES})])
def test_the_reference_firmware_passes(path: str) -> None:
    for result in _runs(path, "reference"):
        failed = "; ".join(c.describe() for c in result.failed_checks)
        assert result.passed, f"{result.name}: {result.ended.value} {result.error} {failed}"


@pytest.mark.parametrize(("fault", "path", "check", "fragment"), [_case(*c) for c in CASES])
def test_a_faulty_firmware_fails_the_check_that_catches_it(
    fault: str, path: str, check: str, fragment: str
) -> None:
    results = _runs(path, f"faulty:{fault}")
    result = results[-1]
    failed = {c.name: c for c in result.failed_checks}
    print(f"\nfaulty:{fault} on {path}: " + "; ".join(c.describe() for c in failed.values()))
    assert not result.passed, f"faulty:{fault} passed {path}"
    matching = [c for n, c in failed.items() if n == check or n.startswith(check + ".")
                or n.startswith(check + "#")]  # fmt: skip
    assert matching, f"{check} did not fail; failed: {sorted(failed)}"
    assert any(fragment in c.describe() for c in matching), [c.describe() for c in matching]
    assert all(c.line is not None for c in matching), "a failure names its YAML line"


def test_bench_faulty_reports_caught_and_missed_kinds(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    hmi = str(ROOT / "scenarios/safety/hmi_heartbeat_sync.yaml")
    rc = faulty_main(["slow_hmi_watchdog", "--suite", hmi, "-j", "1", "--report", str(tmp_path)])
    out = capsys.readouterr().out
    assert rc == 0, out
    assert "slow_hmi_watchdog" in out and "caught by hmi_heartbeat_sync" in out, out
    assert "reaction.heartbeat_loss" in (tmp_path / "faulty.md").read_text()
    # a bend bug is invisible to a scenario without a bend: the campaign says so and fails
    rc = faulty_main(["short_bend", "--suite", hmi, "-j", "1", "--report", str(tmp_path)])
    out = capsys.readouterr().out
    assert rc == 1 and "short_bend" in out and "MISSED after 1 scenario run(s)" in out, out
    assert "**missed**" in (tmp_path / "faulty.md").read_text()
    assert faulty_main(["no_such_kind"]) == 2

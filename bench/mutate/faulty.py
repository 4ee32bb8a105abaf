"""``bench faulty``: every faulty firmware of the project against the shipped suite.

Each faulty firmware (:mod:`bench.controller.faulty`) is the reference controller with one
realistic bug. The suite must fail on every one of them, naming a check: a faulty firmware the
suite passes is a hole in the suite. For each kind this command runs the suite's scenarios,
the one the kind is expected to fail (:data:`CAUGHT_BY`) first and then
the others in file order, and stops at the first failure (a process per scenario run, killed
at its wall-clock deadline). It prints one line per kind, writes ``faulty.json`` and
``faulty.md`` to the report directory, and exits 1 when a kind was missed.

    bench faulty                      # every kind against scenarios/ (and scenarios/safety/)
    bench faulty hard_stop slow_clock -j 2 --report reports/faulty
"""

from __future__ import annotations

import argparse
import json
import logging
import os
import sys
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from bench.errors import BenchError, InputError
from bench.mutate.pool import Done, Job, run_jobs

EXIT_OK, EXIT_MISSED, EXIT_INVALID = 0, 1, 2
#: wall-clock deadline of one scenario run, in seconds
RUN_TIMEOUT_S = 900.0


@dataclass
class Verdict:
    kind: str
    caught: bool
    scenario: str = ""  # the item that failed
    checks: list[str] = field(default_factory=list)  # the checks that failed on it
    message: str = ""  # the first failed check's message (or the run's error)
    expected: str = ""  # the item the table expects to fail, and its check
    runs: int = 0
    wall_s: float = 0.0


#: the shipped scenario each kind is expected to fail first, and the check that names the bug
#: (``bench faulty`` runs that one first, then the rest of the suite; the tests assert it)
CAUGHT_BY: dict[str, tuple[str, str]] = {
    "ignores_estop": ("scenarios/estop_during_motion.yaml", "reaction.estop"),
    "sync_for_alternating": ("scenarios/passive_alternating.yaml", "phase"),
    "past_rom": ("scenarios/passive_alternating.yaml", "range_of_motion"),
    "wrong_scaling": ("scenarios/passive_sync.yaml", "tracking"),
    "no_heartbeat": ("scenarios/passive_sync.yaml", "cycle_times"),
    "stale_counter": ("scenarios/passive_sync.yaml", "e2e"),
    "wrong_crc": ("scenarios/passive_sync.yaml", "e2e"),
    "slow_hmi_watchdog": ("scenarios/safety/hmi_heartbeat_sync.yaml", "reaction.heartbeat_loss"),
    "slow_node_watchdog": ("scenarios/safety/node_heartbeat_sync.yaml", "reaction.heartbeat_loss"),
    "slow_status_watchdog": ("scenarios/safety/status_loss_sync.yaml", "reaction.bus_fault"),
    "high_force_cap": ("scenarios/force_cap.yaml", "reaction.force_cap"),
    "slow_safety_stop": ("scenarios/force_cap.yaml", "reaction.force_cap"),
    "short_ramps": ("scenarios/passive_sync.yaml", "tracking"),
    "e2e_strict": ("scenarios/e2e_isolated_errors.yaml", "reaction.bus_fault"),
    "e2e_lenient": ("scenarios/safety/e2e_sync.yaml", "reaction.bus_fault"),
    "loose_setup": ("scenarios/setup_targets.yaml", "setup"),
    "weak_dead_band": ("scenarios/active.yaml", "active"),
    "slow_clock": ("scenarios/passive_sync.yaml", "tracking"),
    "speed_ignored": ("scenarios/speed_scaling.yaml", "period"),
    "extra_repetition": ("scenarios/passive_sync.yaml", "tracking"),
    "small_elbow": ("scenarios/passive_sync.yaml", "tracking"),
    "hard_stop": ("scenarios/sessions_restart.yaml", "tracking"),
    "right_side_lags": ("scenarios/passive_alternating.yaml", "phase"),
    "left_force_only": ("scenarios/safety/force_cap_sync.yaml", "reaction.force_cap"),
    "drives_only_watchdog": (
        "scenarios/safety/node_heartbeat_sync.yaml",
        "reaction.heartbeat_loss",
    ),
    "left_drives_on_fault": ("scenarios/estop_during_motion.yaml", "reaction.estop"),
    "estop_keeps_stepper": ("scenarios/safety/estop_bend.yaml", "reaction.estop"),
    "estop_unlatches": ("scenarios/estop_during_motion.yaml", "state_machine"),
    "short_bend": ("scenarios/lateral_bend.yaml", "bend_angle"),
    "short_hold": ("scenarios/lateral_bend.yaml", "bend_hold"),
    "ignores_resistance": ("scenarios/active_resistance.yaml", "active"),
    "setup_ignores_fore_aft": ("scenarios/setup_targets.yaml", "setup"),
    "no_cycle_reset": ("scenarios/sessions_restart.yaml", "cycle_count"),
    "wrong_reason": ("scenarios/start_refusals.yaml", "expect"),
    "silent_refusal": ("scenarios/start_refusals.yaml", "expect"),
    "start_without_mode": ("scenarios/start_refusals.yaml", "expect"),
    "masked_heartbeat": ("scenarios/force_cap.yaml", "heartbeat"),
    "wrong_phase": ("scenarios/passive_sync.yaml", "reported_phase"),
    "counter_skip": ("scenarios/passive_sync.yaml", "conformance"),
    "slow_state_cycle": ("scenarios/passive_sync.yaml", "cycle_times"),
    "heartbeat_divider_off_by_one": ("scenarios/passive_sync.yaml", "cycle_means"),
    "slow_reply": ("scenarios/start_refusals.yaml", "command_replies"),
    "right_drive_fault_ignored": ("scenarios/safety/drive_fault_sync.yaml", "reaction.drive_fault"),
    "phi_drive_fault_ignored": (
        "scenarios/safety/drive_fault_alternating.yaml",
        "reaction.drive_fault",
    ),
    "no_force_cap_in_active": ("scenarios/safety/force_cap_active.yaml", "reaction.force_cap"),
    "hmi_watchdog_sync_only": (
        "scenarios/safety/hmi_heartbeat_alternating.yaml",
        "reaction.heartbeat_loss",
    ),
    "reset_while_pressed": ("scenarios/estop_during_motion.yaml", "reaction.estop"),
    "one_sided_bend": ("scenarios/lateral_bend.yaml", "bend_hold"),
    "reply_sequence_stuck": ("scenarios/start_refusals.yaml", "command_replies"),
    "wrong_version": ("scenarios/passive_sync.yaml", "conformance"),
    "level_triggered": ("scenarios/start_refusals.yaml", "command_replies"),
    "filtered_force": ("scenarios/force_cap.yaml", "reaction.force_cap"),
    "slow_setpoints": ("scenarios/passive_sync.yaml", "cycle_times"),
    "bend_reversed": ("scenarios/lateral_bend.yaml", "bend_angle"),
    "resistance_inverted": ("scenarios/active_resistance.yaml", "active"),
    "stop_ignored_in_setup": ("scenarios/start_refusals.yaml", "expect"),
    "reset_keeps_fault": ("scenarios/estop_during_motion.yaml", "state_machine"),
    "reset_while_running": ("scenarios/command_refusals.yaml", "expect"),
    "force_cap_per_axis": ("scenarios/force_cap_diagonal.yaml", "reaction.force_cap"),
    "approach_stop_stalls": ("scenarios/approach_stop.yaml", "setpoint_limits"),
    "telemetry_sides_swapped": ("scenarios/passive_alternating.yaml", "telemetry"),
    "peak_force_not_reset": ("scenarios/approach_stop.yaml", "telemetry"),
    "ready_early": ("scenarios/active.yaml", "setup.start_pose"),
    "estop_only_in_session": ("scenarios/safety/estop_approach.yaml", "reaction.estop"),
    "drive_fault_only_in_session": (
        "scenarios/safety/drive_fault_ready.yaml",
        "reaction.drive_fault",
    ),
    "watchdogs_only_in_session": (
        "scenarios/safety/hmi_heartbeat_approach.yaml",
        "reaction.heartbeat_loss",
    ),
    "approach_stops_like_a_crawl": ("scenarios/safety/force_cap_approach.yaml", "approach_limits"),
    "active_left_force_twice": ("scenarios/active_one_side.yaml", "active"),
    "force_cap_155": ("scenarios/force_cap_slow.yaml", "reaction.force_cap"),
    "force_cap_140": ("scenarios/force_cap_slow.yaml", "reaction.force_cap"),
    "hasty_approach": ("scenarios/passive_sync.yaml", "approach_limits"),
    "rom_ignored_in_sync": ("scenarios/sessions_restart.yaml", "crawl_start"),
    "no_force_plausibility": ("scenarios/forearm_entered_too_long.yaml", "expect"),
    "feedforward_sign_z": ("scenarios/passive_sync.yaml", "setpoint_feedforward"),
    "reply_only_after_command": ("scenarios/command_refusals.yaml", "cycle_times"),
    "setup_waits_for_stuck_drive": ("scenarios/drive_fault_persists.yaml", "expect"),
    "setup_speeds_ignored": ("scenarios/resetup_targets.yaml", "range_of_motion"),
    "wrong_travel": ("scenarios/start_outside_travel.yaml", "setpoint_limits"),
    "bend_plan_kept": ("scenarios/start_outside_travel.yaml", "expect"),
}


def _run_one(arg: tuple[str, str, str]) -> dict[str, Any]:
    """One scenario item (file, item name) against ``faulty:KIND``, in a fresh process."""
    kind, path, name = arg
    logging.disable(logging.WARNING)  # the firmware's own complaints are the expected ones
    from bench.scenario import load_scenario
    from bench.scenario.runner import run_scenario

    [scenario] = [s for s in load_scenario(path) if s.full_id == name]
    r = run_scenario(scenario, firmware=f"faulty:{kind}")
    failed = list(r.failed_checks)
    first = failed[0].describe() if failed else r.error
    return {
        "passed": r.passed,
        "checks": sorted({c.name for c in failed}),
        "message": first,
        "error": r.error,
    }


def _items(suite: list[str]) -> list[tuple[str, str]]:
    """(file, item name) of every scenario under the suite's paths, in file order."""
    from bench.scenario import find_scenarios, load_scenario

    files, errors = find_scenarios(suite)
    if errors:
        raise InputError("; ".join(str(e) for e in errors))
    out: list[tuple[str, str]] = []
    for path in files:
        out.extend((str(path), s.full_id) for s in load_scenario(path))
    return out


def _order(kind: str, items: list[tuple[str, str]]) -> list[tuple[str, str]]:
    """The expected catcher's items first, then the rest in suite order."""

    want = CAUGHT_BY.get(kind, ("", ""))[0]
    first = [it for it in items if Path(it[0]).as_posix().endswith(want)] if want else []
    return first + [it for it in items if it not in first]


class Campaign:
    def __init__(self, kinds: list[str], suite: list[str], jobs: int) -> None:
        self.kinds, self.items, self.jobs = kinds, _items(suite), jobs
        self.queues = {k: _order(k, self.items) for k in kinds}
        self.verdicts: dict[str, Verdict] = {}
        self.errors: dict[str, list[str]] = {}
        self.t0: dict[str, float] = {}

    def run(self, out: Any = None) -> dict[str, Verdict]:

        out = out or sys.stdout
        runs: dict[str, int] = {k: 0 for k in self.kinds}
        active: list[str] = list(self.kinds)
        while active:
            batch = [k for k in active if k not in self.verdicts and self.queues[k]]
            if not batch:
                break
            jobs = []
            for kind in batch[: max(1, self.jobs)]:
                path, name = self.queues[kind].pop(0)
                self.t0.setdefault(kind, time.monotonic())
                jobs.append(Job((kind, path, name), _run_one, (kind, path, name), RUN_TIMEOUT_S))
            for d in run_jobs(jobs, self.jobs):
                self._take(d, runs, CAUGHT_BY, out)
            active = [k for k in self.kinds if k not in self.verdicts]
        for kind in self.kinds:  # no item failed: the suite missed it
            if kind not in self.verdicts:
                exp = CAUGHT_BY.get(kind, ("", ""))
                self.verdicts[kind] = Verdict(
                    kind, False, message="; ".join(self.errors.get(kind, []))[:600],
                    expected=" / ".join(exp), runs=runs[kind],
                    wall_s=time.monotonic() - self.t0.get(kind, time.monotonic()),
                )  # fmt: skip
                self._say(self.verdicts[kind], out)
        return self.verdicts

    def _take(self, d: Done, runs: dict[str, int], table: Any, out: Any) -> None:
        kind, path, name = d.job.key
        runs[kind] += 1
        if d.ok and d.value["passed"]:
            return
        exp = " / ".join(table.get(kind, ("", "")))
        wall = time.monotonic() - self.t0[kind]
        if not d.ok:  # the bench itself failed on this item: no verdict, go on with the next
            last = d.failure.strip().splitlines()[-1] if d.failure.strip() else d.failure
            self.errors.setdefault(kind, []).append(f"{name}: {last}")
            print(f"{kind:28s} bench error on {name}: {last}", file=out, flush=True)
            return
        value = d.value
        v = Verdict(kind, True, name, list(value["checks"]) or ["(run)"],
                    str(value["message"])[:300], exp, runs[kind], wall)  # fmt: skip
        self.verdicts[kind] = v
        self.queues[kind].clear()
        self._say(v, out)

    @staticmethod
    def _say(v: Verdict, out: Any) -> None:
        if v.caught:
            text = f"caught by {v.scenario}: {', '.join(v.checks[:4])}"
        else:
            text = f"MISSED after {v.runs} scenario run(s) (expected: {v.expected})"
        print(f"{v.kind:28s} {text}  [{v.wall_s:.0f} s]", file=out, flush=True)


def describe(kind: str) -> str:
    """The first line of a faulty kind's docstring: what its bug is."""
    from bench.controller.faulty import FAULTS

    lines = (getattr(FAULTS.get(kind), "__doc__", None) or "").strip().splitlines()
    return lines[0] if lines else ""


def write(verdicts: dict[str, Verdict], report: Path) -> tuple[Path, Path]:
    report.mkdir(parents=True, exist_ok=True)

    jp = report / "faulty.json"
    rows = [asdict(v) for v in verdicts.values()]
    jp.write_text(json.dumps({"faulty": rows}, indent=1) + "\n")
    mp = report / "faulty.md"
    lines = ["| faulty firmware | bug | caught by | checks |", "| --- | --- | --- | --- |"]
    for v in verdicts.values():
        doc = describe(v.kind)
        caught = v.scenario if v.caught else "**missed**"
        lines.append(f"| `{v.kind}` | {doc} | {caught} | {', '.join(v.checks)} |")
    n = sum(v.caught for v in verdicts.values())
    lines += ["", f"{n} of {len(verdicts)} faulty firmwares caught."]
    mp.write_text("\n".join(lines) + "\n")
    return jp, mp


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="bench faulty",
        description="Run the project's faulty firmwares against a suite; each must fail.",
        epilog="exit codes: 0 every kind caught, 1 a kind was missed, 2 invalid input",
    )
    p.add_argument("kinds", nargs="*", help="faulty kinds (default: every one)")
    p.add_argument(
        "--suite", action="append", default=None, metavar="PATH",
        help="scenario files or directories (default: scenarios/, with scenarios/safety/)",
    )  # fmt: skip
    p.add_argument("-j", "--jobs", type=int, default=os.cpu_count() or 1, help="worker processes")
    p.add_argument("--report", default="reports/faulty", help="report directory")
    p.add_argument("--list", action="store_true", help="list the kinds and their expected catcher")
    return p


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    from bench.controller.faulty import FAULTS

    if args.list:
        for kind in FAULTS:
            doc = describe(kind)
            print(f"{kind:28s} {' / '.join(CAUGHT_BY.get(kind, ('', '')))}  {doc}")
        return EXIT_OK
    unknown = [k for k in args.kinds if k not in FAULTS]
    if unknown:
        print(f"bench faulty: unknown kind(s) {', '.join(unknown)} (see --list)", file=sys.stderr)
        return EXIT_INVALID
    if args.jobs < 1:
        print("bench faulty: -j must be >= 1", file=sys.stderr)
        return EXIT_INVALID
    suite = args.suite or ["scenarios"]
    try:
        campaign = Campaign(args.kinds or list(FAULTS), suite, args.jobs)
    except (BenchError, InputError) as exc:
        print(f"bench faulty: {exc}", file=sys.stderr)
        return EXIT_INVALID
    t = time.monotonic()
    verdicts = campaign.run()
    jp, mp = write(verdicts, Path(args.report))
    n = sum(v.caught for v in verdicts.values())
    print(f"{n} of {len(verdicts)} faulty firmwares caught in {time.monotonic() - t:.0f} s "
          f"({jp}, {mp})")  # fmt: skip
    return EXIT_OK if n == len(verdicts) else EXIT_MISSED

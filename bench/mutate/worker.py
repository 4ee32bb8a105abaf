"""What runs in a worker process: the control run of one scenario, or one mutant's runs.

A mutant runs its scenarios in the order given (cheapest first) and stops at the first that
fails (failfast). Each scenario has a wall-clock budget: past it, an alarm ends the run as a
firmware death ("timeout"), which also catches a mutant that loops forever inside ``step``.
"""

from __future__ import annotations

import logging
import os
import signal
import time
import warnings
from dataclasses import dataclass, field
from typing import Any

from bench.firmware.api import FirmwareDied
from bench.mutate.model import Mutant, Outcome, Verdict
from bench.report.results import ScenarioResult

#: the environment variable a mutation build of a C firmware reads its active mutant from
C_ENV = "BENCH_MUTANT_ID"


@dataclass
class Target:
    """What the mutants are made of: the Python controller, or a C firmware build."""

    kind: str  # "python" or "c"
    firmware: str  # the spec the scenarios run with
    env: dict[str, str] = field(default_factory=dict)  # set in the worker before any run


@dataclass
class ControlTask:
    target: Target
    scenario: Any  # bench.scenario.Scenario
    seed: int | None
    trace: bool  # record the controller lines the scenario executes
    verbose: bool = False


@dataclass
class ControlResult:
    result: ScenarioResult
    lines: dict[str, list[int]]
    wall_s: float


@dataclass
class Planned:
    scenario: Any
    budget_s: float
    control_wall_s: float


@dataclass
class MutantTask:
    target: Target
    mutant: Mutant
    scenarios: list[Planned]
    seed: int | None
    verbose: bool = False


class _Overrun(FirmwareDied):
    """A scenario ran past its wall-clock budget."""


def _quiet(verbose: bool) -> None:
    if not verbose:
        logging.disable(logging.CRITICAL)  # a mutant logs every cycle it misbehaves
        warnings.simplefilter("ignore")


def _prepare(target: Target, index: int, mutant: Mutant | None) -> Any:
    """Set up the process for mutant ``index``; the Python package (None for C)."""
    os.environ.update(target.env)
    if target.kind == "c":
        os.environ[C_ENV] = str(index)
        return None
    from bench.mutate import firmware
    from bench.mutate.package import MutantPackage

    pkg = MutantPackage(index, mutant)
    firmware.activate(pkg)
    return pkg


def run_control(task: ControlTask) -> ControlResult:
    """One scenario on the unmutated firmware (mutant 0), with the lines it executes."""
    from bench.mutate.package import MutantPackage
    from bench.mutate.reach import LineTracer
    from bench.scenario.runner import ScenarioRun

    _quiet(task.verbose)
    pkg = _prepare(task.target, 0, None)
    t0 = time.perf_counter()
    lines: dict[str, list[int]] = {}
    if task.trace and isinstance(pkg, MutantPackage):
        with LineTracer(f"<{pkg.name}>/") as tracer:
            pkg.load()
            run = ScenarioRun(task.scenario, firmware=task.target.firmware, seed=task.seed)
            out = run.run().result
        lines = {f: sorted(s) for f, s in tracer.lines.items()}
    else:
        run = ScenarioRun(task.scenario, firmware=task.target.firmware, seed=task.seed)
        out = run.run().result
    return ControlResult(out, lines, time.perf_counter() - t0)


def describe_failure(res: ScenarioResult, overrun: str = "") -> tuple[str, tuple[str, ...], str]:
    """(reason, failed check names, message) of a failed scenario result."""
    failed = res.failed_checks
    names = tuple(c.name for c in failed)
    if overrun:
        return "timeout", names or ("firmware",), overrun
    died = [c for c in failed if c.name == "firmware"]
    if died:
        return "raised", names, died[0].message
    if failed:
        msg = failed[0].summary()
        if res.error:
            msg += f" (run {res.ended.value}: {res.error})"
        return "check", names, msg
    return "error", (f"ended {res.ended.value}",), res.error or "the run did not complete"


def run_mutant(task: MutantTask) -> Outcome:
    """The mutant's scenarios in order until one fails."""
    from bench.scenario.runner import ScenarioRun

    _quiet(task.verbose)
    m = task.mutant
    t0 = time.perf_counter()
    try:
        pkg = _prepare(task.target, m.index, m)
        if pkg is not None:
            pkg.load()
    except Exception as exc:
        msg = f"{type(exc).__name__}: {exc}".splitlines()[0]
        return Outcome(
            m,
            Verdict.KILLED,
            "load",
            "",
            (),
            f"the mutant does not load: {msg}",
            0,
            time.perf_counter() - t0,
        )

    fired = {"why": ""}

    def alarm(signum: int, frame: Any) -> None:
        raise _Overrun(fired["why"])

    previous = signal.signal(signal.SIGALRM, alarm)
    try:
        for n, plan in enumerate(task.scenarios, start=1):
            scn = plan.scenario
            fired["why"] = (
                f"ran past its wall-clock budget of {plan.budget_s:.0f} s "
                f"(the reference took {plan.control_wall_s:.1f} s)"
            )
            res: ScenarioResult | None = None
            overrun = ""
            signal.setitimer(signal.ITIMER_REAL, plan.budget_s)
            try:
                res = ScenarioRun(scn, firmware=task.target.firmware, seed=task.seed).run().result
                if any(fired["why"] in c.message for c in res.failed_checks):
                    overrun = fired["why"]
            except _Overrun:
                overrun = fired["why"]
            except Exception as exc:
                return Outcome(
                    m,
                    Verdict.KILLED,
                    "error",
                    scn.full_id,
                    (),
                    f"{type(exc).__name__}: {exc}",
                    n,
                    time.perf_counter() - t0,
                )
            finally:
                signal.setitimer(signal.ITIMER_REAL, 0)
            if overrun or res is None or not res.passed:
                checks: tuple[str, ...] = ("firmware",)
                if res is None:
                    reason, msg = "timeout", overrun
                else:
                    reason, checks, msg = describe_failure(res, overrun)
                return Outcome(
                    m, Verdict.KILLED, reason, scn.full_id, checks, msg, n, time.perf_counter() - t0
                )
    finally:
        signal.signal(signal.SIGALRM, previous)
    return Outcome(
        m, Verdict.SURVIVED, "ran", "", (), "", len(task.scenarios), time.perf_counter() - t0
    )

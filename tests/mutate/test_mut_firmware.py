"""A mutant package runs as a firmware: the control passes a short scenario, a mutant that
breaks the e-stop handling fails it on the e-stop check, and a mutant that raises or hangs is
killed with that reason."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pytest

from bench.firmware import FirmwareError
from bench.mutate import firmware
from bench.mutate.discover import python_mutants_of
from bench.mutate.model import Mutant, Verdict
from bench.mutate.package import MutantPackage, read_sources
from bench.mutate.worker import MutantTask, Planned, Target, run_mutant
from bench.scenario import validate_paths
from bench.scenario.runner import ScenarioRun

RUNS = Path(__file__).resolve().parents[1] / "scenario" / "runs"
TARGET = Target("python", firmware.SPEC)


@pytest.fixture(scope="module")
def estop_scenario() -> object:
    v = validate_paths([str(RUNS / "short_estop.yaml")])
    assert not v.errors
    return v.scenarios[0]


def estop_latch_mutant() -> Mutant:
    """``sm.state is not State.ESTOP_LATCHED`` -> ``is``: a pressed e-stop is never latched."""
    return next(
        m
        for m in python_mutants_of()
        if m.scope == "monitor"  # bench/controller/monitor.py
        and m.operator == "cmp"
        and m.original == "sm.state is not State.ESTOP_LATCHED"
    )


def step_statement(replacement: str) -> Mutant:
    """A hand-made mutant: the first statement of ``ReferenceController.step`` replaced."""
    src = read_sources()["reference.py"].splitlines()
    start = next(i for i, line in enumerate(src) if line.strip() == "def step(self) -> None:")
    n = next(i for i in range(start, len(src)) if src[i].strip() == "now = self._now()")
    col = src[n].index("now")
    base = Mutant("reference.py:ReferenceController.step:del:000000", "reference.py",
                  "ReferenceController.step", "del", n + 1, col, n + 1, len(src[n]),
                  "now = self._now()", replacement, (n + 1, n + 1), index=99)  # fmt: skip
    return replace(base, replacement=replacement)


def run(scenario: object, mutant: Mutant | None) -> object:
    firmware.activate(MutantPackage(mutant.index if mutant else 0, mutant))
    try:
        return ScenarioRun(scenario, firmware=firmware.SPEC).run().result  # type: ignore[arg-type]
    finally:
        firmware.activate(None)


def test_the_control_mutant_passes_a_short_scenario(estop_scenario: object) -> None:
    res = run(estop_scenario, None)
    assert res.passed, [c.describe() for c in res.failed_checks]  # type: ignore[attr-defined]


def test_a_mutant_that_never_latches_the_estop_fails_the_estop_checks(
    estop_scenario: object,
) -> None:
    res = run(estop_scenario, estop_latch_mutant())
    failed = {c.name for c in res.failed_checks}  # type: ignore[attr-defined]
    assert "final_state" in failed or "reaction.estop" in failed, failed


def test_a_mutant_is_killed_with_the_check_and_scenario_that_caught_it(
    estop_scenario: object,
) -> None:
    m = estop_latch_mutant()
    task = MutantTask(TARGET, m, [Planned(estop_scenario, 120.0, 3.0)], None, verbose=True)
    out = run_mutant(task)
    assert (out.verdict, out.reason, out.scenario) == (Verdict.KILLED, "check", "short_estop")
    assert "final_state" in out.checks and out.message


def test_a_controller_that_raises_is_killed_naming_the_exception_and_line(
    estop_scenario: object,
) -> None:
    m = step_statement("now = 1 / 0")
    out = run_mutant(MutantTask(TARGET, m, [Planned(estop_scenario, 120.0, 3.0)], None, True))
    assert (out.verdict, out.reason, out.checks[0]) == (Verdict.KILLED, "raised", "firmware")
    assert f"ZeroDivisionError: division by zero at reference.py:{m.line}" in out.message


def test_a_controller_that_hangs_is_killed_by_the_wall_clock_budget(
    estop_scenario: object,
) -> None:
    m = step_statement("while True: pass")
    out = run_mutant(MutantTask(TARGET, m, [Planned(estop_scenario, 1.5, 0.5)], None, True))
    assert (out.verdict, out.reason) == (Verdict.KILLED, "timeout")
    assert "ran past its wall-clock budget of 2 s (the reference took 0.5 s)" in out.message
    assert out.wall_s < 30.0


def test_bench_mutant_names_the_mutant_to_replay_by_hand(monkeypatch: pytest.MonkeyPatch) -> None:
    m = estop_latch_mutant()
    firmware.activate(None)
    monkeypatch.setenv(firmware.ENV, m.id)
    try:
        pkg = firmware.active()
        assert pkg.mutant is not None and pkg.mutant.id == m.id and pkg.index == m.index
    finally:
        firmware.activate(None)
    monkeypatch.setenv(firmware.ENV, m.id + "0")
    with pytest.raises(FirmwareError, match=f"{firmware.ENV}={m.id}0: no such mutant"):
        firmware.active()
    monkeypatch.delenv(firmware.ENV)
    with pytest.raises(FirmwareError, match="no active mutant in this process"):
        firmware.active()

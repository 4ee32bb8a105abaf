"""How a worker names a kill: a mutant that does not load, and a run that ended in an error
with no failed check."""

from __future__ import annotations

from dataclasses import replace

from bench.mutate import firmware
from bench.mutate.model import Mutant, Verdict
from bench.mutate.package import read_sources
from bench.mutate.worker import MutantTask, Target, describe_failure, run_mutant
from bench.report.results import CheckResult, Ending, ScenarioResult


def test_a_mutant_that_does_not_load_is_killed_with_reason_load() -> None:
    src = read_sources()["states.py"].splitlines()
    n = src.index("import enum")
    broken = "raise ImportError('broken')"
    m = Mutant("states.py:<module>:del:000000", "states.py", "<module>", "del", n + 1, 0,
               n + 1, len(src[n]), src[n], broken, (n + 1, n + 1), index=98)  # fmt: skip
    m = replace(m, replacement=broken)
    out = run_mutant(MutantTask(Target("python", firmware.SPEC), m, [], None, verbose=True))
    assert (out.verdict, out.reason, out.scenarios_run) == (Verdict.KILLED, "load", 0)
    assert out.message == "the mutant does not load: ImportError: broken"


def test_a_run_that_ended_in_an_error_names_the_error() -> None:
    res = ScenarioResult("s", ended=Ending.ERROR, error="PlantError: the arm left the bed")
    assert describe_failure(res) == ("error", ("ended error",), "PlantError: the arm left the bed")
    failed = CheckResult("tracking", 3.2, 1.0, "deg", False, "", 12)
    res = ScenarioResult("s", checks=(failed,), ended=Ending.INTERRUPTED, error="timeout")
    reason, checks, msg = describe_failure(res)
    assert (reason, checks) == ("check", ("tracking",))
    assert msg == "3.2 deg (limit 1 deg) (run interrupted: timeout)"

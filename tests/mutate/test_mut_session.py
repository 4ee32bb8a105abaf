"""The session's bookkeeping without the runs: an interrupted run leaves its matrix (marked as
a sample) and a journal that --resume reads back instead of running those mutants again."""

from __future__ import annotations

import io
import json
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from bench.mutate import session as session_mod
from bench.mutate.model import Mutant, Outcome, Verdict
from bench.mutate.session import Options, Prepared, Session
from bench.mutate.worker import ControlResult, Target
from bench.report.results import ScenarioResult

ESTOP = str(Path(__file__).resolve().parents[1] / "scenario" / "runs" / "short_estop.yaml")


def mutant(n: int) -> Mutant:
    return Mutant(f"reference.py:C.f:cmp:{n:06x}", "reference.py", "C.f", "cmp", n, 0, n, 5,
                  "a < b", "a <= b", (n, n), index=n)  # fmt: skip


MUTANTS = [mutant(n) for n in range(1, 6)]


@pytest.fixture
def fake_runs(monkeypatch: pytest.MonkeyPatch) -> list[str]:
    """No control run, no workers: mutant n is killed when n is odd; records who ran."""
    ran: list[str] = []
    prep = Prepared(Target("python", "python:x:y"), MUTANTS, "fake")
    monkeypatch.setattr(session_mod, "prepare_target", lambda opts: prep)

    def control(self: Session, target: Target, scenarios: list[Any]) -> list[ControlResult]:
        return [ControlResult(ScenarioResult(s.full_id), {}, 1.0) for s in scenarios]

    def mutants(self: Session, target: Target, todo: list[Mutant], *a: Any) -> Iterator[Outcome]:
        for m in todo:
            if m.index == 4 and not self.opts.resume:
                raise KeyboardInterrupt
            ran.append(m.id)
            killed = m.index % 2 == 1
            yield Outcome(m, Verdict.KILLED if killed else Verdict.SURVIVED,
                          "check" if killed else "ran", "short_estop")  # fmt: skip

    monkeypatch.setattr(Session, "_control", control)
    monkeypatch.setattr(Session, "_mutants", mutants)
    return ran


def test_an_interrupted_run_keeps_a_matrix_and_resume_goes_on(
    tmp_path: Path, fake_runs: list[str]
) -> None:
    opts = Options(suite=[ESTOP], report_dir=tmp_path, seed=3, equivalent=tmp_path / "eq.yaml")
    (tmp_path / "eq.yaml").write_text("equivalent: []\n", encoding="utf-8")
    with pytest.raises(KeyboardInterrupt):
        Session(opts, io.StringIO()).run()
    first = list(fake_runs)
    data = json.loads((tmp_path / "mutation.json").read_text(encoding="utf-8"))
    assert data["meta"]["interrupted"] == f"after {len(first)} of 5 mutants"
    assert "Interrupted after" in (tmp_path / "mutation.md").read_text(encoding="utf-8")
    fake_runs.clear()
    opts.resume = True
    out = io.StringIO()
    assert Session(opts, out).run() == 0
    assert set(fake_runs).isdisjoint(first) and len(first) + len(fake_runs) == 5
    assert f"resume: {len(first)} mutant(s) already judged" in out.getvalue()
    totals = json.loads((tmp_path / "mutation.json").read_text(encoding="utf-8"))["totals"]
    assert (totals["run"], totals["killed"]) == (5, 3)


def test_a_time_limit_stops_the_run_with_a_sample(tmp_path: Path, fake_runs: list[str]) -> None:
    (tmp_path / "eq.yaml").write_text("equivalent: []\n", encoding="utf-8")
    opts = Options(suite=[ESTOP], report_dir=tmp_path, equivalent=tmp_path / "eq.yaml",
                   resume=True, time_limit_s=1e-6)  # fmt: skip
    out = io.StringIO()
    assert Session(opts, out).run() == 0
    assert len(fake_runs) == 1
    assert "time limit reached: by --time-limit 1e-06 s after 1 of 5 mutants" in out.getvalue()
    data = json.loads((tmp_path / "mutation.json").read_text(encoding="utf-8"))
    assert data["totals"]["run"] == 1 and "time-limit" in data["meta"]["interrupted"]

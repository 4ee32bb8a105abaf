"""One ``bench mutate`` run: find the mutants, prove the suite on the control, run, report.

1. The scenarios of the suite and the mutants of the target (the reference controller's
   Python sources, or a C firmware's sources built once with every site switchable).
2. The control run: every scenario on the unmutated firmware (mutant 0, loaded the same way as
   the mutants), in the pool. It must pass the whole suite: a suite that fails on the reference
   proves nothing. For the Python target it also records which scenario executes which line.
3. Each mutant in a process of its own, its scenarios cheapest first (the control run's wall
   time), only those that reach its code, stopping at the first failure.
4. The kill matrix (:mod:`bench.mutate.matrix`), written as results come in, and a journal
   that ``--resume`` reads to skip the mutants already judged.
"""

from __future__ import annotations

import json
import sys
import time
from collections import deque
from collections.abc import Callable, Generator, Iterator
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, TextIO

from bench.errors import BenchError, InputError
from bench.mutate import costs as cost_model
from bench.mutate.equivalent import Equivalent, load_equivalents
from bench.mutate.matrix import JOURNAL_NAME, Matrix, outcome_from_dict, reviewed, write
from bench.mutate.model import Mutant, Outcome, Verdict
from bench.mutate.pool import Done, Job, run_jobs
from bench.mutate.reach import reaches
from bench.mutate.worker import (
    ControlResult,
    ControlTask,
    MutantTask,
    Planned,
    Target,
    run_control,
    run_mutant,
)

EXIT_OK, EXIT_FAILED, EXIT_INVALID = 0, 1, 2


class SuiteFailsOnReference(BenchError):
    """The control run failed: the suite cannot judge mutants."""


@dataclass
class Options:
    suite: list[str]
    firmware: str = "reference"
    jobs: int = 1
    max_count: int | None = None
    report_dir: Path = Path("reports/mutation")
    seed: int = 0
    only: list[str] = field(default_factory=list)
    operators: frozenset[str] | None = None
    min_rate: float = 0.0
    equivalent: Path | None = None  # None: the shipped assets/mutation/equivalent.yaml
    costs: Path | None = None  # a previous report, for the control run's order
    scenario_seed: int | None = None  # override the scenarios' seeds
    reach: bool = True  # run a mutant only on the scenarios that execute its code
    resume: bool = False
    #: stop starting mutants after this many seconds of wall time (the rest go unjudged)
    time_limit_s: float | None = None
    budget_factor: float = cost_model.BUDGET_FACTOR
    budget_floor_s: float = cost_model.BUDGET_FLOOR_S
    c_sources: list[Path] = field(default_factory=list)
    build: str | None = None
    cflags: str = ""
    verbose: bool = False


@dataclass
class Prepared:
    target: Target
    mutants: list[Mutant]
    label: str
    cleanup: Callable[[], None] = lambda: None


def prepare_target(opts: Options) -> Prepared:
    """The mutants and the firmware spec the runs use, for ``--firmware``."""
    fw = opts.firmware or "reference"
    if fw == "reference":
        from bench.mutate.discover import python_mutants_of
        from bench.mutate.firmware import SPEC

        if opts.c_sources or opts.build:
            raise InputError("--c-sources and --build go with --firmware sil:PATH")
        return Prepared(
            Target("python", SPEC),
            python_mutants_of(None),
            "reference (Python mutants of bench/controller)",
        )
    if fw.startswith("sil:"):
        from bench.mutate.c_build import build_mutation

        lib = fw[len("sil:") :].strip()
        if not opts.c_sources or not opts.build:
            raise InputError(
                f"--firmware {fw}: a C mutation build needs --c-sources FILE... and "
                "--build 'CMD' (with {src} and {out} for the source and output directories)"
            )
        build = build_mutation(opts.c_sources, opts.build, Path(lib).name, opts.cflags)
        return Prepared(
            Target("c", f"sil:{build.library}"),
            build.mutants,
            f"{fw} (C mutants of {len(opts.c_sources)} file(s))",
            build.cleanup,
        )
    raise InputError(
        f"--firmware {fw}: bench mutate mutates the reference controller (reference) or a C "
        "firmware built from its sources (sil:PATH with --c-sources and --build)"
    )


def _journal(path: Path, ids: set[str]) -> dict[str, Outcome]:
    out: dict[str, Outcome] = {}
    if not path.is_file():
        return out
    for n, line in enumerate(path.read_text(encoding="utf-8").splitlines(), start=1):
        if not line.strip():
            continue
        try:
            o = outcome_from_dict(json.loads(line))
        except (ValueError, KeyError, TypeError) as exc:
            raise InputError(
                f"--resume: unreadable journal entry: {exc}", path=str(path), line=n
            ) from None
        if o.mutant.id in ids:
            out[o.mutant.id] = o
    return out


class Session:
    def __init__(self, opts: Options, out: TextIO | None = None) -> None:
        self.opts = opts
        self.out = out or sys.stdout
        self.started = time.monotonic()

    def say(self, text: str) -> None:
        print(text, file=self.out, flush=True)

    # ------------------------------------------------------------------------------ run
    def run(self) -> int:
        from bench.scenario import validate_paths

        o = self.opts
        self.started = time.monotonic()
        if o.time_limit_s is not None and not o.time_limit_s > 0:
            raise InputError(f"--time-limit {o.time_limit_s}: expected a number of seconds > 0")
        v = validate_paths(o.suite)
        for err in v.errors:
            print(err, file=sys.stderr)
        if v.errors:
            raise InputError(f"{len(v.errors)} invalid scenario file(s) in {', '.join(o.suite)}")
        if not v.scenarios:
            raise InputError(f"no scenarios under {', '.join(o.suite)}")
        scenarios = list(v.scenarios)
        equivalents = load_equivalents(o.equivalent)
        prep = prepare_target(o)
        import bench.plant.pybullet_plant  # noqa: F401  (imported once, before the workers fork)

        try:
            return self._run(scenarios, prep, equivalents)
        finally:
            prep.cleanup()

    def _run(self, scenarios: list[Any], prep: Prepared, eq: dict[str, Equivalent]) -> int:
        from bench.mutate.discover import select

        o = self.opts
        all_ids = {m.id for m in prep.mutants}
        stale = [e for e in eq.values() if e.id not in all_ids]
        chosen = select(prep.mutants, o.only, o.max_count, o.seed, o.operators)
        self.say(
            f"bench mutate: {prep.label}: {len(prep.mutants)} mutants, running "
            f"{len(chosen)}, on {len(scenarios)} scenario(s) with {o.jobs} worker(s)"
        )
        for e in stale:
            self.say(f"stale equivalent entry (line {e.line}): {e.id} names no mutant any more")
        control = self._control(prep.target, scenarios)
        meta = {
            "firmware": o.firmware,
            "suite": ", ".join(o.suite),
            "scenarios": len(scenarios),
            "seed": o.seed,
            "operators": sorted(o.operators) if o.operators else "all",
            "reach_pruning": o.reach and prep.target.kind == "python",
            "control_wall_s": {
                s.full_id: round(c.wall_s, 2) for s, c in zip(scenarios, control, strict=True)
            },
        }
        journal = o.report_dir / JOURNAL_NAME
        o.report_dir.mkdir(parents=True, exist_ok=True)
        done = _journal(journal, all_ids) if o.resume else {}
        if not o.resume:
            journal.write_text("", encoding="utf-8")
        outcomes: list[Outcome] = [done[m.id] for m in chosen if m.id in done]
        todo = [m for m in chosen if m.id not in done]
        if done:
            self.say(f"resume: {len(outcomes)} mutant(s) already judged in {journal}")

        def matrix() -> Matrix:
            return Matrix(reviewed(outcomes, eq), len(prep.mutants), stale, meta)

        t0 = time.monotonic()
        try:
            with journal.open("a", encoding="utf-8") as jf:
                running = self._mutants(prep.target, todo, scenarios, control)
                for outcome in running:
                    outcomes.append(outcome)
                    jf.write(json.dumps(outcome.to_dict()) + "\n")
                    jf.flush()
                    self._progress(len(outcomes), len(chosen), outcome, eq)
                    if len(outcomes) % 10 == 0:
                        meta["in_progress"] = f"{len(outcomes)} of {len(chosen)} mutants judged"
                        write(matrix(), o.report_dir)
                    spent = time.monotonic() - self.started
                    if o.time_limit_s is not None and spent > o.time_limit_s:
                        running.close()  # kills the mutants still running
                        meta.pop("in_progress", None)
                        meta["interrupted"] = (
                            f"by --time-limit {o.time_limit_s:g} s after {len(outcomes)} of "
                            f"{len(chosen)} mutants"
                        )
                        self.say(f"time limit reached: {meta['interrupted']}")
                        break
        except KeyboardInterrupt:
            meta.pop("in_progress", None)
            meta["interrupted"] = f"after {len(outcomes)} of {len(chosen)} mutants"
            write(matrix(), o.report_dir)  # what was judged so far: a fair sample
            raise
        meta.pop("in_progress", None)
        final = matrix()
        jp, mp = write(final, o.report_dir)
        self._summary(final, time.monotonic() - t0, jp, mp)
        rate = final.rate
        ok = rate is None or rate >= o.min_rate
        if not ok:
            self.say(
                f"kill rate {100.0 * (rate or 0.0):.1f} % is below --min-rate "
                f"{100.0 * o.min_rate:.1f} %"
            )
        return EXIT_OK if ok else EXIT_FAILED

    # ------------------------------------------------------------------------------ control
    def _control(self, target: Target, scenarios: list[Any]) -> list[ControlResult]:
        o = self.opts
        previous = cost_model.from_report(o.costs) if o.costs is not None else None
        guess = cost_model.estimate(scenarios, previous)
        # the control run runs everything: the longest first packs the pool best
        order = sorted(range(len(scenarios)), key=lambda i: -guess[i])
        trace = o.reach and target.kind == "python"
        jobs = [
            Job(
                i,
                run_control,
                ControlTask(target, scenarios[i], o.scenario_seed, trace, o.verbose),
                max(600.0, 20.0 * scenarios[i].timeout_s),
            )
            for i in order
        ]
        self.say(f"control run: {len(scenarios)} scenario(s) on the unmutated firmware")
        results: dict[int, ControlResult] = {}
        failures: list[str] = []
        for d in run_jobs(jobs, o.jobs):
            scn = scenarios[d.job.key]
            if not d.ok:
                failures.append(f"{scn.full_id}: {d.failure}")
                continue
            res: ControlResult = d.value
            results[d.job.key] = res
            r = res.result
            mark = "PASS" if r.passed else "FAIL"
            self.say(f"  {mark} {scn.full_id}  ({r.sim_time_s:.1f} s sim, {res.wall_s:.1f} s wall)")
            if not r.passed:
                why = "; ".join(c.describe() for c in r.failed_checks) or r.error
                failures.append(f"{scn.full_id} ({scn.path}:{scn.line}): {why}")
        if failures:
            raise SuiteFailsOnReference(
                "the suite fails on the unmutated firmware (mutant 0), so it cannot judge "
                "mutants; fix the suite or the firmware first:\n  " + "\n  ".join(failures)
            )
        return [results[i] for i in range(len(scenarios))]

    # ------------------------------------------------------------------------------ mutants
    def plan(
        self, mutant: Mutant, scenarios: list[Any], control: list[ControlResult], prune: bool
    ) -> list[Planned]:
        """The scenarios a mutant runs, cheapest first: those that reach its code."""
        o = self.opts
        idx = [i for i in range(len(scenarios)) if not prune or reaches(mutant, control[i].lines)]
        idx.sort(key=lambda i: (control[i].wall_s, scenarios[i].full_id))
        return [
            Planned(
                scenarios[i],
                cost_model.budget(control[i].wall_s, o.budget_factor, o.budget_floor_s),
                control[i].wall_s,
            )
            for i in idx
        ]

    def _mutants(
        self,
        target: Target,
        todo: list[Mutant],
        scenarios: list[Any],
        control: list[ControlResult],
    ) -> Generator[Outcome, None, None]:
        o = self.opts
        prune = o.reach and target.kind == "python"
        # an unreached mutant is judged at once, but reported in its place in the run order, so
        # that the mutants judged at any moment are a fair sample of the selection
        instant: deque[Outcome] = deque()

        def jobs() -> Iterator[Job]:
            for m in todo:
                plan = self.plan(m, scenarios, control, prune)
                if not plan:
                    instant.append(
                        Outcome(m, Verdict.SURVIVED, "unreached", message="no scenario reaches it")
                    )
                    continue
                timeout = sum(p.budget_s for p in plan) + 60.0
                task = MutantTask(target, m, plan, o.scenario_seed, o.verbose)
                yield Job(m, run_mutant, task, timeout)

        for d in run_jobs(jobs(), o.jobs):
            while instant:
                yield instant.popleft()
            yield self._outcome(d)
        while instant:
            yield instant.popleft()

    @staticmethod
    def _outcome(d: Done) -> Outcome:
        m: Mutant = d.job.key
        if d.ok:
            out: Outcome = d.value
            return replace(out, wall_s=d.wall_s)
        kind, _, text = d.failure.partition(": ")
        return Outcome(m, Verdict.KILLED, kind, "", (), f"the worker process: {text}", 0, d.wall_s)

    # ------------------------------------------------------------------------------ output
    def _progress(self, n: int, total: int, o: Outcome, eq: dict[str, Equivalent]) -> None:
        m = o.mutant
        verdict = o.verdict.upper()
        if o.verdict == Verdict.SURVIVED and m.id in eq:
            verdict = "EQUIVALENT"
        if o.killed:
            by = f"{o.scenario} / {', '.join(o.checks)}" if o.scenario else o.message
            how = f"{o.reason} by {by}"
        elif o.reason == "unreached":
            how = "no scenario reaches it"
        else:
            how = f"passed {o.scenarios_run} scenario(s)"
        width = len(str(total))
        self.say(
            f"[{n:{width}d}/{total}] {verdict:<9} {m.id}  {m.file}:{m.line}  "
            f"{m.original[:40]!r} -> {m.mutated[:40]!r}  {how}  ({o.wall_s:.1f} s)"
        )

    def _summary(self, mx: Matrix, wall_s: float, jp: Path, mp: Path) -> None:
        t = mx.totals()
        rate = "n/a" if t["kill_rate"] is None else f"{100.0 * t['kill_rate']:.1f} %"
        self.say("")
        self.say(
            f"mutants: {t['run']} run of {t['discovered']}: {t['killed']} killed, "
            f"{t['survived']} survived ({t['unreached']} unreached), "
            f"{t['equivalent']} equivalent; kill rate {rate}  ({wall_s:.0f} s)"
        )
        survivors = [x for x in mx.outcomes if x.verdict == Verdict.SURVIVED]
        for x in sorted(survivors, key=lambda x: (x.mutant.file, x.mutant.line)):
            m = x.mutant
            self.say(f"  survived {m.id}  {m.file}:{m.line}  {m.original!r} -> {m.mutated!r}")
        if mx.stale:
            self.say(
                f"{len(mx.stale)} stale equivalent entr(y/ies): "
                + ", ".join(e.id for e in mx.stale)
            )
        self.say(f"kill matrix: {mp}, {jp}")

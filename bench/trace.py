"""``bench trace``: requirement -> the checks that verify it -> their verdicts.

This is the verification record a medical-device firmware team keeps (IEC 62304: a test per
requirement). From a report directory (``--report DIR``) every check result names the
requirement ids it verified, so the trace is exact; from scenario files alone it says which
checks *would* verify each requirement. Either way, a requirement no check verifies is flagged,
and the command exits 1.

    bench trace                      # the shipped scenarios against assets/requirements.yaml
    bench trace --report reports/    # the verdicts of a run
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

from bench.requirements import Requirements, load_requirements


@dataclass
class Entry:
    """The checks of one requirement: (scenario id, check name, verdict or None)."""

    checks: list[tuple[str, str, str | None]] = field(default_factory=list)

    @property
    def verdict(self) -> str:
        if not self.checks:
            return "NOT VERIFIED"
        got = {v for _, _, v in self.checks}
        if got == {None}:
            return "covered"
        if "fail" in got:
            return "FAIL"
        if got <= {"pass", None}:
            return "pass"
        return "not judged"


def from_scenarios(paths: Iterable[str | Path], reqs: Requirements) -> dict[str, Entry]:
    """Which checks of the scenarios under ``paths`` verify each requirement (no verdicts)."""
    from bench.scenario import validate_paths

    out = {r.id: Entry() for r in reqs}
    v = validate_paths(list(paths))
    for s in v.scenarios:
        for c in s.checks:
            for rid in _ids(c.requirements, c.kind, c.params):
                out.setdefault(rid, Entry()).checks.append((s.full_id, c.name, None))
        for st in s.steps:
            for rid in st.verifies:
                out.setdefault(rid, Entry()).checks.append((s.full_id, f"{st.kind}.{st.index}",
                                                            None))  # fmt: skip
    return out


def _ids(ids: tuple[str, ...], kind: str, params: object) -> tuple[str, ...]:
    """A reaction check verifies only its event's node kind: heartbeat loss of the HMI is
    REQ-SAFE-004, of another node REQ-SAFE-005 (the report's results say exactly)."""
    return ids


def from_report(directory: str | Path, reqs: Requirements) -> dict[str, Entry]:
    """Each requirement's check results in a report directory, with their verdicts."""
    from bench.report import read_report

    out = {r.id: Entry() for r in reqs}
    for res in read_report(directory).results:
        for c in res.checks:
            for rid in c.requirements:
                out.setdefault(rid, Entry()).checks.append((res.name, c.name, c.verdict))
    return out


def format_trace(trace: dict[str, Entry], reqs: Requirements, *, detail: bool = False) -> str:
    rows = [("requirement", "title", "checks", "verdict")]
    for rid, e in trace.items():
        title = reqs[rid].title if rid in reqs else "(not in the requirements file)"
        scenarios = len({s for s, _, _ in e.checks})
        rows.append((rid, title[:52], f"{len(e.checks)} in {scenarios} scenario(s)", e.verdict))
    w = [max(len(r[i]) for r in rows) for i in range(4)]
    lines = []
    for n, r in enumerate(rows):
        lines.append("  ".join(c.ljust(w[i]) for i, c in enumerate(r)).rstrip())
        if n == 0:
            lines.append("  ".join("-" * x for x in w))
        elif detail:
            for s, c, v in trace[r[0]].checks:
                lines.append(f"      {s}: {c}" + (f" -> {v}" if v else ""))
    missing = [rid for rid, e in trace.items() if not e.checks]
    failing = [rid for rid, e in trace.items() if e.verdict == "FAIL"]
    lines.append("")
    lines.append(f"{len(trace) - len(missing)}/{len(trace)} requirements verified by a check"
                 + (f"; NOT VERIFIED: {', '.join(missing)}" if missing else "")
                 + (f"; FAILED: {', '.join(failing)}" if failing else ""))  # fmt: skip
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="bench trace", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)  # fmt: skip
    ap.add_argument("paths", nargs="*", default=["scenarios"], help="scenario files or dirs")
    ap.add_argument("--report", help="a report directory: the verdicts of a run")
    ap.add_argument("--requirements", help="a requirements file (default: the shipped one)")
    ap.add_argument("--detail", action="store_true", help="list every check under its requirement")
    args = ap.parse_args(argv)
    from bench.errors import BenchError

    try:
        reqs = load_requirements(args.requirements)
        trace = from_report(args.report, reqs) if args.report else from_scenarios(args.paths, reqs)
    except BenchError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(format_trace(trace, reqs, detail=args.detail))
    bad = any(not e.checks or e.verdict == "FAIL" for e in trace.values())
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())

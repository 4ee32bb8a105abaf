"""``bench show DIR``: a summary table of a report directory."""

from __future__ import annotations

from collections.abc import Sequence

from bench.report.json_report import Report
from bench.report.results import Ending, ScenarioResult

EXIT_OK, EXIT_FAILED = 0, 1


def _fmt(v: float | None, spec: str) -> str:
    return "-" if v is None else format(v, spec)


def status_word(r: ScenarioResult) -> str:
    """PASS only for a completed run whose every check passed and whose verdict is known."""
    if not r.verdict_known:
        return "UNKNOWN"
    if r.ended is Ending.PENDING:
        return "PENDING"
    if r.ended is Ending.INTERRUPTED:
        return "INTERRUPTED"
    if r.ended is Ending.ERROR:
        return "ERROR"
    if r.ended is Ending.NOT_APPLICABLE:
        return "N/A"
    return "PASS" if r.passed else "FAIL"


_status = status_word


def format_table(report: Report) -> str:
    """A table row per scenario, then one line per failed check or unfinished run."""
    head = ("scenario", "result", "checks", "sim_s", "wall_s", "frames", "bus_%", "seed")
    rows: list[Sequence[str]] = [head]
    for r in report.results:
        ok = sum(c.passed for c in r.checks)
        rows.append(
            (
                r.name,
                _status(r),
                f"{ok}/{len(r.checks)}",
                _fmt(r.sim_time_s, ".2f"),
                _fmt(r.wall_time_s, ".2f"),
                str(r.frames),
                _fmt(r.bus_load_pct, ".1f"),
                str(r.seed),
            )
        )
    widths = [max(len(row[i]) for row in rows) for i in range(len(head))]
    numeric = {2, 3, 4, 5, 6, 7}
    lines = []
    for n, row in enumerate(rows):
        cells = [
            cell.rjust(widths[i]) if i in numeric and n else cell.ljust(widths[i])
            for i, cell in enumerate(row)
        ]
        lines.append("  ".join(cells).rstrip())
        if n == 0:
            lines.append("  ".join("-" * w for w in widths))
    details = []
    for r in report.results:
        for c in r.failed_checks:
            where = f"{r.path}:{c.line}" if r.path and c.line is not None else r.path
            details.append(f"  FAIL {r.name} {c.describe()}" + (f"  ({where})" if where else ""))
        if not r.verdict_known:
            details.append(f"  UNKNOWN {r.name}: the report gives no verdict for it")
        elif r.ended is Ending.PENDING:
            details.append(f"  PENDING {r.name}: not run (the run stopped before it)")
        elif r.ended is not Ending.COMPLETED:
            details.append(f"  {_status(r)} {r.name}: {r.error or r.ended.value}")
    s = sum(r.passed for r in report.results)
    na = sum(r.ended is Ending.NOT_APPLICABLE for r in report.results)
    state = "" if report.finished else " (run not finished: the report may be partial)"
    apart = f", {na} not applicable (not counted)" if na else ""
    total = f"{s}/{len(report.results) - na} scenarios passed{apart}{state}"
    return "\n".join([*lines, *(["", *details] if details else []), "", total])


def exit_code(results: Sequence[ScenarioResult], finished: bool = True) -> int:
    """0 when the run finished and every applicable scenario passed (and one did), 1 otherwise
    (a failed check, an error, an interruption, a scenario not run, an unknown verdict, a run
    that never finished); a scenario the firmware cannot run is counted apart."""
    run = [r for r in results if r.ended is not Ending.NOT_APPLICABLE or not r.verdict_known]
    ok = finished and run and all(r.passed for r in run)
    return EXIT_OK if ok else EXIT_FAILED

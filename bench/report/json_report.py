"""``report.json``: every scenario's result, rewritten atomically after each scenario.

Layout::

    {"format": "crawl-bench-report", "version": 1, "started_utc": ..., "updated_utc": ...,
     "finished": false,             # true once the run closed normally
     "summary": {"scenarios": 3, "passed": 2, "failed": 1, "interrupted": 0, "errors": 0,
                 "not_applicable": 0, "pending": 0},
     "meta": {...},                 # what the runner wants to record (bench version, argv, ...)
     "scenarios": [{"name", "passed", "ended", "error", "checks": [...], "sim_time_s",
                    "wall_time_s", "frames", "bus_load_pct", "seed", "plots",
                    "files": {"stem", "log", "record": [npz, json]}, ...}, ...]}

Every scenario of the run is listed from the start with ``"ended": "pending"``, so a run killed
outright (SIGKILL) still shows what it never ran. ``files`` maps the scenario's id to its files
in the directory (the names are :func:`bench.report.files.file_stem` of the id).
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

from bench.errors import InputError
from bench.report.files import atomic_write_text
from bench.report.results import Ending, ScenarioResult

FORMAT = "crawl-bench-report"
VERSION = 1
REPORT_JSON = "report.json"


def utc_now() -> str:
    return datetime.now(timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")


def summary(results: Sequence[ScenarioResult]) -> dict[str, int]:
    return {
        "scenarios": len(results),
        "passed": sum(r.passed for r in results),
        "failed": sum(r.ended is Ending.COMPLETED and not r.passed for r in results),
        "interrupted": sum(r.ended is Ending.INTERRUPTED for r in results),
        "errors": sum(r.ended is Ending.ERROR for r in results),
        "not_applicable": sum(r.ended is Ending.NOT_APPLICABLE for r in results),
        "pending": sum(r.ended is Ending.PENDING for r in results),
    }


def report_dict(
    results: Sequence[ScenarioResult],
    *,
    started_utc: str | None = None,
    finished: bool = False,
    meta: Mapping[str, Any] | None = None,
    plots: Mapping[str, Sequence[str]] | None = None,
    pending: Sequence[ScenarioResult] = (),
) -> dict[str, Any]:
    """``pending``: the scenarios not run yet, listed after ``results``."""
    results = [*results, *pending]
    entries = []
    for r in results:
        d = r.to_dict()
        d["plots"] = list((plots or {}).get(r.name, []))
        entries.append(d)
    return {
        "format": FORMAT,
        "version": VERSION,
        "started_utc": started_utc or utc_now(),
        "updated_utc": utc_now(),
        "finished": finished,
        "summary": summary(results),
        "meta": dict(meta or {}),
        "scenarios": entries,
    }


def write_report_json(
    path: str | Path,
    results: Sequence[ScenarioResult],
    *,
    started_utc: str | None = None,
    finished: bool = False,
    meta: Mapping[str, Any] | None = None,
    plots: Mapping[str, Sequence[str]] | None = None,
    pending: Sequence[ScenarioResult] = (),
) -> Path:
    """Write (atomically: temp file + ``os.replace``) the report of ``results`` so far."""
    data = report_dict(
        results, started_utc=started_utc, finished=finished, meta=meta, plots=plots, pending=pending
    )
    return atomic_write_text(path, json.dumps(data, indent=2, allow_nan=False) + "\n")


@dataclass(frozen=True)
class Report:
    """A ``report.json`` read back."""

    path: Path
    results: tuple[ScenarioResult, ...]
    finished: bool
    started_utc: str = ""
    updated_utc: str = ""
    meta: Mapping[str, Any] = field(default_factory=dict)
    plots: Mapping[str, tuple[str, ...]] = field(default_factory=dict)


def read_report(path: str | Path) -> Report:
    """Read ``report.json`` (or the one in a directory); errors name the file."""
    p = Path(path)
    if p.is_dir():
        p = p / REPORT_JSON
    try:
        data = json.loads(p.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise InputError("no report here", path=str(p)) from None
    except (OSError, ValueError) as exc:
        raise InputError(f"cannot read the report: {exc}", path=str(p)) from None
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise InputError(f"not a {FORMAT} file", path=str(p))
    try:
        results = tuple(ScenarioResult.from_dict(s) for s in data.get("scenarios", []))
        plots = {str(s["name"]): tuple(s.get("plots", [])) for s in data.get("scenarios", [])}
    except (KeyError, TypeError, ValueError) as exc:
        raise InputError(f"malformed scenario entry: {exc!r}", path=str(p)) from None
    return Report(
        path=p,
        results=results,
        finished=bool(data.get("finished", False)),
        started_utc=str(data.get("started_utc", "")),
        updated_utc=str(data.get("updated_utc", "")),
        meta=dict(data.get("meta") or {}),
        plots=plots,
    )

"""Write a report directory incrementally: after each scenario, every file is complete.

The runner holds one :class:`ReportWriter` for a run and calls :meth:`ReportWriter.add` after
each scenario; ``report.json`` and ``junit.xml`` are rewritten atomically each time and the
scenario's plots are written once, so a crash mid-run leaves what was written so far (with
``"finished": false`` in ``report.json``).
"""

from __future__ import annotations

import logging
import re
from collections.abc import Mapping
from pathlib import Path
from types import TracebackType
from typing import Any

from bench.report.json_report import REPORT_JSON, utc_now, write_report_json
from bench.report.junit import JUNIT_XML, write_junit
from bench.report.results import ScenarioResult, Timeseries

log = logging.getLogger(__name__)


def slug(name: str) -> str:
    """A file-name-safe form of a scenario id: ``a[b=1-c=x]`` -> ``a_b=1-c=x``."""
    return re.sub(r"[^A-Za-z0-9_.=-]+", "_", name).strip("_") or "scenario"


class ReportWriter:
    """Accumulates scenario results and keeps the report directory up to date."""

    def __init__(
        self, directory: str | Path, meta: Mapping[str, Any] | None = None, plots: bool = True
    ) -> None:
        self.directory = Path(directory)
        self.directory.mkdir(parents=True, exist_ok=True)
        self.meta = dict(meta or {})
        self.plots_enabled = plots
        self.results: list[ScenarioResult] = []
        self.plots: dict[str, list[str]] = {}
        self.started_utc = utc_now()
        self.finished = False
        self._flush()

    @property
    def json_path(self) -> Path:
        return self.directory / REPORT_JSON

    @property
    def junit_path(self) -> Path:
        return self.directory / JUNIT_XML

    def add(self, result: ScenarioResult, series: Timeseries | None = None) -> None:
        """Record one scenario (plots first, so report.json never names a missing PNG)."""
        if any(r.name == result.name for r in self.results):
            raise ValueError(f"scenario '{result.name}' is already in the report")
        files: list[str] = []
        if series is not None and self.plots_enabled:
            files = self._plot(result, series)
        self.results.append(result)
        self.plots[result.name] = files
        self._flush()

    def _plot(self, result: ScenarioResult, series: Timeseries) -> list[str]:
        from bench.report.plots import plot_handle_path, plot_joints

        base = slug(result.name)
        files = []
        joints = plot_joints(self.directory / f"{base}_joints.png", series, result.name)
        files.append(joints.name)
        if any(
            s.handle_measured_m is not None or s.handle_predicted_m is not None
            for s in series.sides.values()
        ):
            handle = plot_handle_path(self.directory / f"{base}_handle.png", series, result.name)
            files.append(handle.name)
        return files

    def close(self, finished: bool = True) -> None:
        """Mark the run finished (or not) and write the final files."""
        self.finished = finished
        self._flush()

    def _flush(self) -> None:
        write_report_json(
            self.json_path,
            self.results,
            started_utc=self.started_utc,
            finished=self.finished,
            meta=self.meta,
            plots=self.plots,
        )
        write_junit(self.junit_path, self.results)
        log.debug("report: %d scenario(s) in %s", len(self.results), self.directory)

    def __enter__(self) -> ReportWriter:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close(finished=exc_type is None)

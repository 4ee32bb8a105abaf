"""Write a report directory incrementally: after each scenario, every file is complete.

The runner holds one :class:`ReportWriter` for a run and calls :meth:`ReportWriter.add` after
each scenario; ``report.json`` and ``junit.xml`` are rewritten atomically each time and the
scenario's plots are written once, so a crash mid-run leaves what was written so far (with
``"finished": false`` in ``report.json``). ``index.html`` (:mod:`bench.report.html`) is
rewritten with them, and the machine's replays (:mod:`bench.report.video`) are rendered from the
run record after each scenario as ``video`` asks (``none``, ``failed``, ``all``).
"""

from __future__ import annotations

import logging
import re
from collections.abc import Mapping
from pathlib import Path
from types import TracebackType
from typing import Any

from bench.report.files import atomic_write_text
from bench.report.json_report import REPORT_JSON, utc_now, write_report_json
from bench.report.junit import JUNIT_XML, write_junit
from bench.report.results import ScenarioResult, Timeseries

log = logging.getLogger(__name__)

#: the error text of a scenario listed but not run
PENDING_TEXT = "not run (the run had not reached it when the report was last written)"


def slug(name: str) -> str:
    """A file-name-safe form of a scenario id: ``a[b=1-c=x]`` -> ``a_b=1-c=x``."""
    return re.sub(r"[^A-Za-z0-9_.=-]+", "_", name).strip("_") or "scenario"


class ReportWriter:
    """Accumulates scenario results and keeps the report directory up to date."""

    def __init__(
        self,
        directory: str | Path,
        meta: Mapping[str, Any] | None = None,
        plots: bool = True,
        *,
        html: bool = True,
        video: str = "none",
        video_options: Any = None,
    ) -> None:
        from bench.report.video import VIDEO_MODES

        if video not in VIDEO_MODES:
            raise ValueError(f"video mode '{video}': expected one of {', '.join(VIDEO_MODES)}")
        self.directory = Path(directory)
        self.directory.mkdir(parents=True, exist_ok=True)
        self.meta = dict(meta or {})
        self.plots_enabled = plots
        self.html_enabled = html
        self.video = video
        self.video_options = video_options
        self.results: list[ScenarioResult] = []
        #: scenarios listed by :meth:`plan` and not added yet, in order
        self.pending: dict[str, ScenarioResult] = {}
        self.plots: dict[str, list[str]] = {}
        self.videos: dict[str, list[Any]] = {}
        self._sections: list[str] = []
        self.started_utc = utc_now()
        self.finished = False
        self._flush()

    @property
    def json_path(self) -> Path:
        return self.directory / REPORT_JSON

    @property
    def junit_path(self) -> Path:
        return self.directory / JUNIT_XML

    @property
    def html_path(self) -> Path:
        from bench.report.html import INDEX_HTML

        return self.directory / INDEX_HTML

    def plan(self, scenarios: Any) -> None:
        """List every scenario of the run as pending (not run) before the first one runs, so a
        run killed outright still shows what it never ran."""
        from bench.report.results import Ending

        for s in scenarios:
            r = ScenarioResult.of(s, ended=Ending.PENDING, error=PENDING_TEXT)
            if r.name not in self.pending:
                self.pending[r.name] = r
        self._flush()

    def add(
        self, result: ScenarioResult, series: Timeseries | None = None, record: Any = None
    ) -> None:
        """Record one scenario (plots first, so report.json never names a missing PNG).

        ``record``: the scenario's :class:`bench.scenario.record.RunRecord`, for the extra plots,
        the page's timeline and the replays; when not given, ``SLUG.npz``/``SLUG.json`` in the
        directory are read if they are there.
        """
        if any(r.name == result.name for r in self.results):
            raise ValueError(f"scenario '{result.name}' is already in the report")
        base = result.file_stem
        record_error = ""
        if record is None and (self.html_enabled or self.video != "none" or self.plots_enabled):
            from bench.report.html import load_record

            record, record_error = load_record(self.directory, base)
        files: list[str] = []
        if series is not None and self.plots_enabled:
            files = self._plot(result, series)
        if record is not None and self.plots_enabled:
            files += self._record_plots(result, record)
        self.results.append(result)
        self.pending.pop(result.name, None)
        self.plots[result.name] = files
        scan = None
        if self.html_enabled or self.video != "none":
            from bench.report.html import scenario_log

            scan = scenario_log(self.directory, base, result, record)
        clips = self._videos(result, record, scan)
        self.videos[result.name] = clips
        if self.html_enabled:
            from bench.report.html import scenario_section

            self._sections.append(
                scenario_section(
                    len(self.results) - 1,
                    result,
                    self.directory,
                    plots=files,
                    videos=clips,
                    record=record,
                    record_error=record_error,
                    scan=scan,
                )
            )
        self._flush()

    def _plot(self, result: ScenarioResult, series: Timeseries) -> list[str]:
        from bench.report.plots import plot_handle_path, plot_joints

        base = result.file_stem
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

    def _record_plots(self, result: ScenarioResult, record: Any) -> list[str]:
        """The plots that need the record: alternation, lateral bend, handle forces."""
        from bench.report.plots import record_plots

        try:
            return [
                p.name for p in record_plots(self.directory, result.file_stem, record, result.name)
            ]
        except Exception:  # a plot must not cost the report
            log.exception("%s: could not draw the record's plots", result.name)
            return []

    def _videos(self, result: ScenarioResult, record: Any, scan: Any) -> list[Any]:
        if self.video == "none" or record is None:
            return []
        from bench.report.html import setup_track, state_label
        from bench.report.video import render_clips

        try:
            return render_clips(
                self.directory,
                result,
                record,
                self.video,
                setup=setup_track(scan),
                options=self.video_options,
                state_name=state_label,
            )
        except Exception:  # a replay must not cost the report
            log.exception("%s: could not render the replay", result.name)
            return []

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
            pending=list(self.pending.values()),
        )
        write_junit(self.junit_path, [*self.results, *self.pending.values()])
        if self.html_enabled:
            from bench.report.html import page

            text = page(
                [*self.results, *self.pending.values()],
                self._sections,
                finished=self.finished,
                started_utc=self.started_utc,
                updated_utc=utc_now(),
                meta=self.meta,
            )
            atomic_write_text(self.html_path, text)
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

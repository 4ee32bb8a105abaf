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
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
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


@dataclass(frozen=True)
class RenderSettings:
    """What a scenario's report files hold: plots, the page section, replays (``video``)."""

    plots: bool = True
    html: bool = True
    video: str = "none"
    video_options: Any = None


@dataclass
class Rendered:
    """A scenario's report files, drawn by :func:`render`: plot and replay file names, and its
    section of ``index.html`` drawn for position ``index``; ``timings`` says how long it took."""

    plots: tuple[str, ...] = ()
    clips: tuple[Any, ...] = ()
    section: str | None = None
    index: int = 0
    timings: dict[str, float] = field(default_factory=dict)


def render(
    directory: Path,
    settings: RenderSettings,
    result: ScenarioResult,
    series: Timeseries | None,
    record: Any,
    *,
    index: int,
    plots: Sequence[str] | None = None,
    clips: Sequence[Any] | None = None,
) -> Rendered:
    """Draw one scenario's plots, replays and page section into ``directory`` (no report.json:
    :meth:`ReportWriter.add_rendered` takes it from here). ``plots``/``clips``: already drawn.
    ``record``: when None, ``SLUG.npz``/``SLUG.json`` in the directory are read if there."""
    t0 = time.perf_counter()
    base = result.file_stem
    record_error = ""
    if record is None and (settings.html or settings.video != "none" or settings.plots):
        from bench.report.html import load_record

        record, record_error = load_record(directory, base)
    files: list[str] = list(plots or ())
    if plots is None and settings.plots:
        if series is not None:
            files = _plot(directory, result, series)
        if record is not None:
            files += _record_plots(directory, result, record)
    t1 = time.perf_counter()
    scan = None
    if settings.html or (settings.video != "none" and clips is None):
        from bench.report.html import scenario_log

        scan = scenario_log(directory, base, result, record)
    t2 = time.perf_counter()
    drawn = list(clips) if clips is not None else _videos(directory, settings, result, record, scan)
    t3 = time.perf_counter()
    section = None
    if settings.html:
        from bench.report.html import scenario_section

        section = scenario_section(
            index,
            result,
            directory,
            plots=files,
            videos=drawn,
            record=record,
            record_error=record_error,
            scan=scan,
        )
    t4 = time.perf_counter()
    timings = {"plots": t1 - t0 + t3 - t2, "report_files": t2 - t1 + t4 - t3}
    return Rendered(tuple(files), tuple(drawn), section, index, timings)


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

    @property
    def settings(self) -> RenderSettings:
        """What :func:`render` draws for this writer (picklable: a worker process renders too)."""
        return RenderSettings(self.plots_enabled, self.html_enabled, self.video, self.video_options)

    def add(
        self, result: ScenarioResult, series: Timeseries | None = None, record: Any = None
    ) -> Rendered:
        """Record one scenario (plots first, so report.json never names a missing PNG).

        ``record``: the scenario's :class:`bench.scenario.record.RunRecord`, for the extra plots,
        the page's timeline and the replays; when not given, ``SLUG.npz``/``SLUG.json`` in the
        directory are read if they are there.
        """
        self._check_new(result)
        rendered = render(
            self.directory, self.settings, result, series, record, index=len(self.results)
        )
        self.add_rendered(result, rendered)
        return rendered

    def _check_new(self, result: ScenarioResult) -> None:
        if any(r.name == result.name for r in self.results):
            raise ValueError(f"scenario '{result.name}' is already in the report")

    def add_rendered(self, result: ScenarioResult, rendered: Rendered) -> None:
        """Record one scenario whose files :func:`render` wrote (here or in a worker process);
        a page section drawn for another position is drawn again for this one."""
        self._check_new(result)
        index = len(self.results)
        if self.html_enabled and (rendered.section is None or rendered.index != index):
            again = render(
                self.directory,
                RenderSettings(False, True, "none", None),
                result,
                None,
                None,
                index=index,
                plots=rendered.plots,
                clips=rendered.clips,
            )
            rendered = replace(rendered, section=again.section, index=index)
        self.results.append(result)
        self.pending.pop(result.name, None)
        self.plots[result.name] = list(rendered.plots)
        self.videos[result.name] = list(rendered.clips)
        if self.html_enabled and rendered.section is not None:
            self._sections.append(rendered.section)
        t0 = time.perf_counter()
        self._flush()
        rendered.timings["report_files"] = (
            rendered.timings.get("report_files", 0.0) + time.perf_counter() - t0
        )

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


def _plot(directory: Path, result: ScenarioResult, series: Timeseries) -> list[str]:
    from bench.report.plots import plot_handle_path, plot_joints

    base = result.file_stem
    files = []
    joints = plot_joints(directory / f"{base}_joints.png", series, result.name)
    files.append(joints.name)
    if any(
        s.handle_measured_m is not None or s.handle_predicted_m is not None
        for s in series.sides.values()
    ):
        handle = plot_handle_path(directory / f"{base}_handle.png", series, result.name)
        files.append(handle.name)
    return files


def _record_plots(directory: Path, result: ScenarioResult, record: Any) -> list[str]:
    """The plots that need the record: alternation, lateral bend, handle forces."""
    from bench.report.plots import record_plots

    try:
        return [p.name for p in record_plots(directory, result.file_stem, record, result.name)]
    except Exception:  # a plot must not cost the report
        log.exception("%s: could not draw the record's plots", result.name)
        return []


def _videos(
    directory: Path, settings: RenderSettings, result: ScenarioResult, record: Any, scan: Any
) -> list[Any]:
    if settings.video == "none" or record is None:
        return []
    from bench.report.html import setup_track, state_label
    from bench.report.video import render_clips

    try:
        return render_clips(
            directory,
            result,
            record,
            settings.video,
            setup=setup_track(scan),
            options=settings.video_options,
            state_name=state_label,
        )
    except Exception:  # a replay must not cost the report
        log.exception("%s: could not render the replay", result.name)
        return []

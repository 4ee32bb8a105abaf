"""The items of a campaign and running one: what a worker process (or a Dask worker) is given
and what it sends back.

An :class:`Item` names a scenario by its file and id, so it pickles small and a worker loads
the scenario itself (once per file: :func:`scenario_of`). :func:`run_item` runs it exactly as
``bench run`` does: the CAN log, the run record, the plots, the replays and the page section go
into the report directory; the result and what was drawn come back as an :class:`ItemOutcome`,
which the parent adds to its report in the order the items were listed.
"""

from __future__ import annotations

import logging
import os
import tempfile
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from bench.errors import InputError

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class RunOptions:
    """The options of ``bench run`` that every item of a campaign shares."""

    bus: str | None = None
    firmware: str | None = None
    clock: str | None = None
    seed: int | None = None
    binding: str | None = None
    params: Mapping[str, Any] = field(default_factory=dict)
    max_sim_s: float | None = None
    gui: bool = False
    settings: Any = None  # bench.report.writer.RenderSettings


@dataclass(frozen=True)
class Item:
    """One scenario of a campaign: listed ``index``-th, from ``path`` (line ``line``)."""

    index: int
    full_id: str
    path: str
    line: int | None = None
    timeout_s: float = 0.0
    expected_sim_s: float | None = None  # from an earlier run of the same item, when known


@dataclass
class ItemOutcome:
    """What :func:`run_item` sends back: the result, the report files drawn for it, where the
    wall time went, and (``files``, for a worker without the parent's disk) the files' bytes."""

    index: int
    result: Any  # bench.report.results.ScenarioResult
    rendered: Any  # bench.report.writer.Rendered
    timings: dict[str, float] = field(default_factory=dict)
    files: dict[str, bytes] | None = None
    pid: int = 0


def items_of(scenarios: Sequence[Any], expected: Mapping[str, float] | None = None) -> list[Item]:
    """Items for validated scenarios, in their order; ``expected``: sim seconds by id."""
    exp = expected or {}
    return [
        Item(i, s.full_id, str(s.path), s.line, float(s.timeout_s), exp.get(s.full_id))
        for i, s in enumerate(scenarios)
    ]


def in_shard(index: int, shard: tuple[int, int]) -> bool:
    """Whether the ``index``-th listed item (from 0) is in shard K of N: every N-th item from
    the K-th, so shards differ by one item at most and the split depends only on the list."""
    k, n = shard
    return index % n == k - 1


def parse_shard(text: str) -> tuple[int, int]:
    """``--shard K/N`` -> (K, N), 1 <= K <= N."""
    k, sep, n = text.partition("/")
    try:
        kk, nn = int(k), int(n)
    except ValueError:
        kk = nn = 0
    if not sep or nn < 1 or not 1 <= kk <= nn:
        raise InputError(f"--shard {text}: expected K/N with 1 <= K <= N, e.g. 2/4")
    return kk, nn


_SCENARIOS: dict[tuple[str, str, float | None], dict[str, Any]] = {}


def scenario_of(item: Item, opts: RunOptions) -> Any:
    """The item's :class:`bench.scenario.Scenario`, loaded from its file (cached per process)."""
    from bench.scenario import load_scenario

    key = (item.path, repr(sorted(opts.params.items())), opts.max_sim_s)
    if key not in _SCENARIOS:
        variants = load_scenario(item.path, dict(opts.params), max_sim_s=opts.max_sim_s)
        _SCENARIOS[key] = {s.full_id: s for s in variants}
    found = _SCENARIOS[key].get(item.full_id)
    if found is None:
        raise InputError(f"no scenario '{item.full_id}' in the file", path=item.path)
    return found


def run_item(
    item: Item,
    opts: RunOptions,
    report_dir: str | Path | None,
    *,
    progress: Callable[[float, float], None] | None = None,
    scenario: Any = None,
    sigterm: bool = True,
) -> ItemOutcome:
    """Run one item and draw its report files into ``report_dir``; with no ``report_dir`` (a
    worker on another machine) into a temporary directory, sent back as bytes."""
    from bench.report.writer import RenderSettings, render
    from bench.scenario.runner import ScenarioRun

    scn = scenario if scenario is not None else scenario_of(item, opts)
    settings = opts.settings if opts.settings is not None else RenderSettings()
    with _ReportDir(report_dir) as (directory, ship):
        run = ScenarioRun(
            scn,
            bus=opts.bus,
            firmware=opts.firmware,
            clock=opts.clock,
            seed=opts.seed,
            report_dir=directory,
            progress=progress,
            gui=opts.gui,
            binding=opts.binding,
            sigterm=sigterm,
        )
        out = run.run()
        rendered = render(directory, settings, out.result, out.series, out.record, index=item.index)
        timings = dict(out.timings)
        timings.update(rendered.timings)
        files = None
        if ship:
            files = {p.name: p.read_bytes() for p in sorted(directory.iterdir()) if p.is_file()}
    return ItemOutcome(item.index, out.result, rendered, timings, files, os.getpid())


class _ReportDir:
    """``report_dir`` as it is (ship False), or a temporary directory removed after (True)."""

    def __init__(self, report_dir: str | Path | None) -> None:
        self._given = Path(report_dir) if report_dir is not None else None
        self._tmp: tempfile.TemporaryDirectory[str] | None = None

    def __enter__(self) -> tuple[Path, bool]:
        if self._given is not None:
            self._given.mkdir(parents=True, exist_ok=True)
            return self._given, False
        self._tmp = tempfile.TemporaryDirectory(prefix="bench-item-")
        return Path(self._tmp.name), True

    def __exit__(self, *exc: object) -> None:
        if self._tmp is not None:
            self._tmp.cleanup()


def write_files(report_dir: Path, files: Mapping[str, bytes]) -> None:
    """Put the files a remote worker sent back into the report directory."""
    from bench.report.files import atomic_write_bytes

    for name, data in files.items():
        if "/" in name or name.startswith("."):
            raise ValueError(f"a worker sent back a file named {name!r}")
        atomic_write_bytes(report_dir / name, data)

"""pytest plugin: scenario YAML files become test items (``pytest scenarios/``).

Registered as the ``pytest11`` entry point ``crawl_bench``. One item per scenario and per
parametrisation (``scenarios/patient_sweep.yaml::patient_sweep[patient=male_p95-speed=0.5]``);
running an item calls ``bench.scenario.runner.run_scenario`` and fails when the result does,
listing each failed check with the ``file:line`` of the YAML that asked for it. A file that does
not load fails at collection with the loader's ``file:line: message``.

Which YAML files are scenarios:

* a ``.yaml``/``.yml`` file named on the command line;
* every YAML file under a directory of ``--bench-scenarios DIR`` or the ini ``bench_scenarios``;
* a YAML file carrying the scenario ``$schema`` line
  (``# yaml-language-server: $schema=.../scenario.schema.json``), except inside the ini
  ``testpaths``: the project's own test tree holds deliberately broken fixtures, so a plain
  ``pytest`` never collects them (name the file, or its directory with ``--bench-scenarios``).

Options: ``--bench-bus SPEC`` (default: the scenario's; a plain ``virtual`` bus becomes a
channel of its own per item, ``virtual:<worker>-<item>``, so items in parallel under xdist never
share one), ``--bench-firmware``, ``--bench-clock``, ``--bench-seed`` (override the scenario's),
``--bench-report DIR`` (each item's run reports under ``DIR/STEM/``, STEM the file stem of the
item's id, see bench.report.files.file_stem; this plugin writes ``DIR/report.json`` and
``DIR/junit.xml`` over all items).
"""

from __future__ import annotations

import hashlib
import importlib
import logging
import os
import re
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

log = logging.getLogger(__name__)

SUFFIXES = (".yaml", ".yml")
SCHEMA_MARK = re.compile(r"^\s*#.*\$schema=\S*scenario\.schema\.json", re.MULTILINE)
HEAD_CHARS = 2000
RESULT_PROPERTY = "bench_result"
RUNNER_MODULE = "bench.scenario.runner"
CLOCKS = ("virtual", "realtime")

# -- options --------------------------------------------------------------------------------


def _firmware_option(value: str) -> str:
    import argparse

    from bench.firmware import spec_problem

    problem = spec_problem(value)
    if problem:
        raise argparse.ArgumentTypeError(problem)
    return value


def pytest_addoption(parser: pytest.Parser) -> None:
    group = parser.getgroup("crawl-bench", "crawl-bench scenarios")
    group.addoption(
        "--bench-scenarios",
        action="append",
        default=[],
        metavar="DIR",
        help="every YAML file under DIR is a scenario (repeatable)",
    )
    group.addoption(
        "--bench-bus",
        default=None,
        metavar="SPEC",
        help="bus spec for every scenario (virtual, virtual:NAME, socketcan:vcan0, ...); "
        "default: the scenario's, a plain 'virtual' made unique per item",
    )
    group.addoption(
        "--bench-firmware",
        default=None,
        metavar="SPEC",
        type=_firmware_option,
        help="firmware under test: reference, external, faulty:KIND, python:module:factory, "
        "sil:PATH (default: the scenario's)",
    )
    group.addoption("--bench-clock", default=None, choices=CLOCKS, help="bench clock")
    group.addoption("--bench-seed", default=None, type=int, metavar="N", help="random seed")
    group.addoption(
        "--bench-report",
        default=None,
        metavar="DIR",
        help="write report.json and junit.xml of the scenarios (and each run's files) to DIR",
    )
    parser.addini(
        "bench_scenarios",
        type="paths",
        default=[],
        help="directories whose YAML files are crawl-bench scenarios",
    )


def pytest_configure(config: pytest.Config) -> None:
    config.addinivalue_line("markers", "bench_scenario: a crawl-bench scenario from a YAML file")
    report = config.getoption("bench_report", None)
    if report and not hasattr(config, "workerinput"):  # the xdist controller, or no xdist
        from bench.report import ReportWriter

        meta = {"runner": "pytest", "args": [str(a) for a in config.invocation_params.args]}
        here = config.invocation_params.dir
        writer = ReportWriter(_resolved(here, report), meta=meta, plots=False)
        config.pluginmanager.register(_Reporter(writer), "crawl_bench_report")


class _Reporter:
    """Collects every scenario result (from the workers too) into one report directory."""

    def __init__(self, writer: Any) -> None:
        self.writer = writer

    def pytest_runtest_logreport(self, report: pytest.TestReport) -> None:
        if report.when != "call":
            return
        from bench.report import ScenarioResult

        for name, value in report.user_properties:
            if name != RESULT_PROPERTY:
                continue
            try:
                data: Any = value
                self.writer.add(ScenarioResult.from_dict(data))
            except ValueError as exc:  # the same scenario twice (reruns): keep the first
                log.warning("bench report: %s", exc)

    def pytest_sessionfinish(self, session: pytest.Session, exitstatus: int) -> None:
        self.writer.close(finished=exitstatus != pytest.ExitCode.INTERRUPTED)


# -- which files ----------------------------------------------------------------------------


def pytest_collect_file(file_path: Path, parent: pytest.Collector) -> ScenarioFile | None:
    if file_path.suffix not in SUFFIXES:
        return None
    if not is_scenario_file(parent.config, file_path):
        return None
    return ScenarioFile.from_parent(parent, path=file_path)


def _resolved(base: Path, raw: str | os.PathLike[str]) -> Path:
    p = Path(raw)
    return (p if p.is_absolute() else base / p).resolve()


def _under(path: Path, root: Path) -> bool:
    return path == root or root in path.parents


def scenario_dirs(config: pytest.Config) -> list[Path]:
    """``--bench-scenarios`` (relative to the invocation directory) and the ini paths."""
    here = config.invocation_params.dir
    dirs = [_resolved(here, d) for d in config.getoption("bench_scenarios") or []]
    dirs += [Path(p).resolve() for p in config.getini("bench_scenarios") or []]
    return dirs


def _explicit(config: pytest.Config) -> set[Path]:
    here = config.invocation_params.dir
    return {_resolved(here, str(a).split("::")[0]) for a in config.args}


def _testpaths(config: pytest.Config) -> list[Path]:
    root = config.rootpath
    out: list[Path] = []
    for raw in config.getini("testpaths") or []:
        matches = list(root.glob(raw)) if any(c in raw for c in "*?[") else [root / raw]
        out.extend(m.resolve() for m in matches)
    return out


def has_schema_mark(path: Path) -> bool:
    """The first lines carry ``$schema=...scenario.schema.json`` (a YAML language-server hint)."""
    try:
        with path.open(encoding="utf-8", errors="replace") as fh:
            head = fh.read(HEAD_CHARS)
    except OSError:
        return False
    return SCHEMA_MARK.search(head) is not None


def is_scenario_file(config: pytest.Config, path: Path) -> bool:
    """See the module doc: named, under a scenario directory, or marked outside testpaths."""
    p = path.resolve()
    if p in _explicit(config):
        return True
    if any(_under(p, d) for d in scenario_dirs(config)):
        return True
    if not has_schema_mark(p):
        return False
    return not any(_under(p, t) for t in _testpaths(config))


# -- collection -----------------------------------------------------------------------------


class ScenarioFile(pytest.File):
    """A scenario file: one item per parametrisation; a bad file fails at collection."""

    def collect(self) -> Iterator[pytest.Item]:
        from bench.errors import ScenarioError
        from bench.scenario import load_scenario

        try:
            scenarios = load_scenario(self.path)
        except ScenarioError as exc:
            raise self.CollectError(f"invalid scenario: {exc}") from None
        for s in scenarios:
            yield ScenarioItem.from_parent(self, name=s.full_id, scenario=s)


class ScenarioFailed(Exception):
    """A scenario ran and did not pass; carries its ScenarioResult."""

    def __init__(self, result: Any) -> None:
        super().__init__(result.name)
        self.result = result


class ScenarioItem(pytest.Item):
    """One runnable scenario."""

    def __init__(self, *, scenario: Any, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.scenario = scenario
        self.result: Any = None
        self.add_marker(pytest.mark.bench_scenario)

    # -- running --------------------------------------------------------------------------
    def run_kwargs(self) -> dict[str, Any]:
        """What ``run_scenario`` gets besides the scenario: options over the scenario's own."""
        cfg, s = self.config, self.scenario
        report = cfg.getoption("bench_report", None)
        report_dir = None
        if report:
            from bench.report.files import file_stem

            # a safe, bounded, unique directory per item (the same stems as bench run's files)
            report_dir = _resolved(cfg.invocation_params.dir, report) / file_stem(s.full_id)
        seed = cfg.getoption("bench_seed", None)
        return {
            "bus": self.bus_spec(),
            "firmware": cfg.getoption("bench_firmware", None) or s.firmware,
            "clock": cfg.getoption("bench_clock", None) or s.clock,
            "seed": s.seed if seed is None else int(seed),
            "report_dir": report_dir,
        }

    def bus_spec(self) -> str:
        """``--bench-bus``, else the scenario's; a plain ``virtual`` gets a channel of its own."""
        given = self.config.getoption("bench_bus", None)
        if given:
            return str(given)
        spec = str(self.scenario.bus).strip()
        if spec != "virtual":
            return spec
        from bench.report import slug

        worker = getattr(self.config, "workerinput", {}).get("workerid", "main")
        digest = hashlib.sha1(self.nodeid.encode("utf-8")).hexdigest()[:8]
        return f"virtual:{worker}-{slug(self.scenario.full_id)}-{digest}"

    def runtest(self) -> None:
        try:
            runner = importlib.import_module(RUNNER_MODULE)
        except ImportError as exc:
            pytest.fail(f"cannot import the scenario runner {RUNNER_MODULE}: {exc}", pytrace=False)
        try:
            result = runner.run_scenario(self.scenario, **self.run_kwargs())
        except Exception as exc:
            from bench.report import Ending, ScenarioResult

            err = ScenarioResult.of(
                self.scenario, ended=Ending.ERROR, error=f"{type(exc).__name__}: {exc}"
            )
            self.user_properties.append((RESULT_PROPERTY, err.to_dict()))
            raise
        self.result = result
        self.user_properties.append((RESULT_PROPERTY, result.to_dict()))
        if not result.passed:
            raise ScenarioFailed(result)

    # -- reporting ------------------------------------------------------------------------
    def _where(self, line: int | None) -> str:
        try:
            shown = os.path.relpath(self.path, self.config.invocation_params.dir)
        except ValueError:  # another drive (Windows)
            shown = str(self.path)
        if shown.startswith(".."):
            shown = str(self.path)
        return f"{shown}:{line}" if line else shown

    def _yaml_line(self, line: int | None) -> str:
        if not line:
            return ""
        try:
            text = self.path.read_text(encoding="utf-8").splitlines()[line - 1]
        except (OSError, IndexError, UnicodeDecodeError):
            return ""
        return text.strip()

    def failure_text(self, result: Any) -> str:
        """The failed checks, each with the YAML line that asked for it."""
        s = self.scenario
        head = f"scenario {result.name} failed ({self._where(s.line)})"
        lines = [head]
        ended = getattr(result.ended, "value", str(result.ended))
        if ended != "completed":
            lines.append(f"  run {ended}: {result.error or 'no detail'}")
        for c in result.failed_checks:
            lines.append(f"{self._where(c.line)}: {c.describe()}")
            snippet = self._yaml_line(c.line)
            if snippet:
                lines.append(f"    | {snippet}")
        passed = [c.name for c in result.checks if c.passed]
        if passed:
            lines.append(f"  passed: {', '.join(passed)}")
        return "\n".join(lines)

    def repr_failure(
        self,
        excinfo: pytest.ExceptionInfo[BaseException],
        style: Any = None,
    ) -> str | Any:
        if isinstance(excinfo.value, ScenarioFailed):
            return self.failure_text(excinfo.value.result)
        from bench.errors import BenchError

        if isinstance(excinfo.value, BenchError):
            return (
                f"{self._where(self.scenario.line)}: scenario {self.scenario.full_id}: "
                f"{type(excinfo.value).__name__}: {excinfo.value}"
            )
        return super().repr_failure(excinfo, style=style)

    def reportinfo(self) -> tuple[Path, int | None, str]:
        line = self.scenario.line
        return self.path, (line - 1) if line else None, f"scenario {self.scenario.full_id}"

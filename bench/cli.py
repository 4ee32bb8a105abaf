"""The bench command line: run scenarios against a firmware and report what happened."""

from __future__ import annotations

import argparse
import contextlib
import importlib
import logging
import math
import os
import pkgutil
import signal
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import bench.perf
from bench import limits
from bench.errors import BenchError, InputError

EXIT_OK, EXIT_FAILED, EXIT_INVALID = 0, 1, 2
EXIT_CODES = "exit codes: 0 every scenario passed, 1 a check failed or a run did not finish, " \
    "2 invalid input (an option, a scenario, device, patient, binding or DBC file)"  # fmt: skip
#: the bench's log records of a run, in its report directory
RUN_LOG = "bench.log"
#: the largest seed (numpy's seeds are unsigned 32-bit words)
MAX_SEED = 2**32 - 1


def _perf_targets() -> list[str]:
    return sorted(m.name for m in pkgutil.iter_modules(bench.perf.__path__))


def _cmd_perf(args: argparse.Namespace) -> int:
    mod = importlib.import_module(f"bench.perf.{args.target}")
    rc: int = mod.main(args.rest)
    return rc


def _cmd_device(args: argparse.Namespace) -> int:
    from bench.device import load_device

    dev = load_device(args.device, args.patient)
    arm = dev.arm
    print(f"device  {dev.name}  ({dev.path})")
    print(f"patient {dev.patient.name}  ({dev.patient_path})")
    print("arm     l1={:.4f} l2={:.4f} l3={:.4f} l4={:.4f} m".format(*arm.lengths))
    return EXIT_OK


def _overrides(items: list[str] | None) -> dict[str, Any]:
    """``-p speed=0.5`` -> ``{"speed": 0.5}`` (the value is read as YAML)."""

    from bench.yamlio import yaml_value

    out: dict[str, Any] = {}
    for item in items or []:
        name, sep, value = item.partition("=")
        if not sep or not name.strip():
            raise InputError(f"-p {item!r}: expected NAME=VALUE")
        try:
            out[name.strip()] = yaml_value(value)
        except InputError as exc:
            raise InputError(f"-p {item!r}: {exc}") from None
    return out


def _seed(text: str) -> int:
    """``--seed``: an integer 0 .. 2**32 - 1."""
    try:
        n = int(text, 10)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
    if not 0 <= n <= MAX_SEED:
        raise argparse.ArgumentTypeError(f"{n} is outside 0 .. {MAX_SEED}")
    return n


def _positive_s(text: str) -> float:
    """A number of seconds > 0 (not NaN, not infinity)."""
    try:
        x = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number of seconds") from None
    if not (math.isfinite(x) and x > 0):
        raise argparse.ArgumentTypeError(f"{text!r}: expected a number of seconds > 0")
    return x


def _check_bus_spec(spec: str | None) -> None:
    from bench.canbus.bus import parse_spec, spec_problem

    if spec is not None:
        problem = spec_problem(spec)
        if problem:
            raise InputError(f"--bus: {problem}")
        s = parse_spec(spec)
        channel = s.channel or "vcan0"
        if s.interface == "socketcan" and not os.path.exists(f"/sys/class/net/{channel}"):
            raise InputError(
                f"--bus {spec}: no network interface '{channel}' on this machine "
                "(bench vcan-up brings up vcan0)"
            )


def _report_dir(raw: str) -> Path:
    """``--report DIR``: created when missing; a file, a path under a file or a directory the
    bench cannot write is an input error naming it."""
    d = Path(raw)
    for parent in [d, *d.parents]:
        if parent.exists() and not parent.is_dir():
            what = "is a file" if parent == d else f"is under {parent}, which is a file"
            raise InputError(f"--report {raw}: {what}, not a directory")
    try:
        d.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"--report {raw}: cannot create the directory: {exc.strerror}") from None
    if not os.access(d, os.W_OK | os.X_OK):
        raise InputError(f"--report {raw}: the directory is not writable")
    return d


#: the environment variable holding the default of ``bench run -j``
JOBS_ENV = "BENCH_JOBS"


def _jobs(given: int | None) -> int:
    """``-j N``, else ``$BENCH_JOBS``, else one per core."""
    if given is None:
        raw = os.environ.get(JOBS_ENV, "").strip()
        if not raw:
            return os.cpu_count() or 1
        try:
            given = int(raw)
        except ValueError:
            raise InputError(f"{JOBS_ENV}={raw!r}: expected a number of workers") from None
    if given < 1:
        raise InputError(f"-j {given}: expected at least one worker")
    return given


def _expected_sim_s(report_dir: Path) -> dict[str, float]:
    """Simulated seconds each scenario took when it last ran into ``report_dir`` (for the
    progress bars), read before the new run writes over its report."""
    from bench.report import read_report

    if not (report_dir / "report.json").is_file():
        return {}
    try:
        old = read_report(report_dir)
    except InputError:
        return {}
    return {r.name: r.sim_time_s for r in old.results if r.sim_time_s > 0}


def _cmd_run(args: argparse.Namespace) -> int:
    from bench.campaign import Item, Progress, RunOptions, items_of, make_executor, parse_shard
    from bench.campaign.items import in_shard
    from bench.report import Ending, ReportWriter, format_table, read_report
    from bench.report.show import status_word
    from bench.scenario import validate_paths

    _check_firmware_spec(args.firmware)
    _check_bus_spec(args.bus)
    shard = parse_shard(args.shard) if args.shard is not None else None
    jobs = _jobs(args.jobs)
    binding = _binding_file(args.binding)
    params = _overrides(args.param)
    v = validate_paths(args.paths, params, max_sim_s=args.max_sim_s)
    for err in v.errors:
        print(err, file=sys.stderr)
    if v.errors:
        print(f"{len(v.errors)} invalid scenario file(s): nothing run", file=sys.stderr)
        return EXIT_INVALID
    if not v.scenarios:
        print("no scenarios found", file=sys.stderr)
        return EXIT_INVALID
    from bench.firmware import is_lockstep

    for scn in v.scenarios:
        fw, clock = args.firmware or scn.firmware, args.clock or scn.clock
        if not is_lockstep(fw) and clock != "realtime":
            raise InputError(
                f"firmware '{fw}' runs on the wall clock: use --clock realtime",
                path=str(scn.path),
                line=scn.line,
            )
    scenarios = list(v.scenarios)
    if shard is not None:
        scenarios = [s for i, s in enumerate(scenarios) if in_shard(i, shard)]
    report_dir = _report_dir(args.report)
    items = items_of(scenarios, _expected_sim_s(report_dir))
    meta = {"bus": args.bus, "firmware": args.firmware, "clock": args.clock, "seed": args.seed,
            "shard": args.shard}  # fmt: skip
    writer = ReportWriter(
        report_dir, meta={k: v for k, v in meta.items() if v is not None}, video=args.video
    )
    writer.plan(scenarios)
    opts = RunOptions(
        bus=args.bus,
        firmware=args.firmware,
        clock=args.clock,
        seed=args.seed,
        binding=str(binding) if binding is not None else None,
        params=params,
        max_sim_s=args.max_sim_s,
        gui=args.gui,
        settings=writer.settings,
    )
    if args.gui:
        jobs = 1  # one window at a time
    shared = next((s for s in scenarios if (args.bus or s.bus) != "virtual"
                   or not is_lockstep(args.firmware or s.firmware)), None)  # fmt: skip
    if shared is not None:
        # a real bus or an external firmware is one for the whole run: its items go one by one
        if args.executor not in (None, "local", "serial"):
            raise InputError(
                f"--executor {args.executor}: scenario '{shared.full_id}' runs on bus "
                f"'{args.bus or shared.bus}' with firmware '{args.firmware or shared.firmware}', "
                "which this machine's runs share: run it here, with -j 1"
            )
        jobs = 1
    tty = sys.stderr.isatty() and sys.stdout.isatty()
    progress = Progress(items, tty=tty, enabled=not args.quiet)
    results: list[Any] = []
    interrupted = False
    stop = _StopSignal()
    log_counts: _RunLog | None = None
    by_index: dict[int, Item] = {i.index: i for i in items}
    try:
        with stop, run_log(report_dir, args.verbose) as log_counts, progress:
            executor = make_executor(
                args.executor, jobs, progress=progress.update, scenarios=scenarios,
                items=len(items), stop_requested=lambda: stop.name is not None,
            )  # fmt: skip
            with executor:
                executor.start(items, opts, report_dir)
                got: dict[int, Any] = {}
                next_index = 0
                stopping = False
                try:
                    for out in executor.outcomes():
                        if stop.name and not stopping:
                            stopping = True
                            executor.stop()
                        if out is None:
                            continue
                        r = out.result
                        progress.finished(out.index, status_word(r), r.wall_time_s, r.sim_time_s)
                        if r.ended is Ending.INTERRUPTED:
                            interrupted = True
                            if not stopping:
                                stopping = True
                                executor.stop()
                        got[out.index] = out
                        while next_index in got and not interrupted:
                            _add(writer, got.pop(next_index), by_index, results, progress)
                            next_index += 1
                except KeyboardInterrupt:
                    interrupted = True
                    if executor.in_process:
                        raise
                    executor.stop()
                    for out in executor.outcomes():
                        if out is not None:
                            got[out.index] = out
                finally:
                    # what finished after a gap or an interruption: in the listed order
                    for index in sorted(got):
                        _add(writer, got.pop(index), by_index, results, progress)
            interrupted = interrupted or stop.name is not None
    except KeyboardInterrupt:
        interrupted = True
    finally:
        writer.close(finished=not interrupted and not writer.pending)
        interrupted = interrupted or bool(writer.pending)
    print()
    print(format_table(read_report(report_dir)))
    print(f"report: {writer.json_path}, {writer.junit_path}, {writer.html_path}")
    if log_counts is not None and log_counts.warnings:
        print(
            f"details: {report_dir / RUN_LOG} ({log_counts.warnings} warning(s) of the bench's "
            "nodes and firmware during the run)"
        )
    if interrupted:
        print(
            "run interrupted: the report holds the scenarios finished so far; the rest are "
            "listed as pending",
            file=sys.stderr,
        )
        return EXIT_FAILED
    from bench.report import exit_code

    # as bench show: a scenario the firmware cannot run is counted apart, never as passed
    return exit_code(results)


def _add(writer: Any, out: Any, items: dict[int, Any], results: list[Any], progress: Any) -> None:
    """One item's outcome into the report, and its verdict lines on stdout."""
    writer.add_rendered(out.result, out.rendered)
    results.append(out.result)
    item = items[out.index]
    progress.above("\n".join(_result_lines(item.path, out.result)), sys.stdout)


def _result_lines(path: str, r: Any) -> list[str]:
    """A scenario's verdict line, its failed checks (file:line) and how its run ended."""
    from bench.report.show import status_word

    lines = [f"{status_word(r)} {r.name}  ({r.sim_time_s:.1f} s sim, {r.wall_time_s:.1f} s wall)"]
    for c in r.failed_checks:
        where = f"{path}:{c.line}" if c.line else str(path)
        lines.append(f"     {where}: {c.describe()}")
    if r.ended.value != "completed":
        lines.append(f"     run {r.ended.value}: {r.error}")
    return lines


class _StopSignal:
    """SIGTERM between scenarios (or while a report is written): remembered, then the run stops
    after the current step of work, with the rest left pending. Inside a scenario's steps the
    runner turns it into an interruption of that scenario."""

    def __init__(self) -> None:
        self.name: str | None = None
        self._previous: Any = None

    def _handler(self, signum: int, frame: Any) -> None:
        self.name = signal.Signals(signum).name

    def __enter__(self) -> _StopSignal:
        try:
            self._previous = signal.signal(signal.SIGTERM, self._handler)
        except ValueError:  # not the main thread: nothing to install
            self._previous = None
        return self

    def __exit__(self, *exc: object) -> None:
        if self._previous is not None:
            signal.signal(signal.SIGTERM, self._previous)


def _cmd_validate(args: argparse.Namespace) -> int:
    from bench.scenario import validate_paths

    v = validate_paths(args.paths, _overrides(args.param))
    for err in v.errors:
        print(err)
    bad = len(v.errors)
    print(
        f"{len(v.files)} file(s), {len(v.scenarios)} scenario(s) valid"
        if not bad
        else f"{bad} error(s); {len(v.scenarios)} scenario(s) valid",
        file=sys.stderr if bad else sys.stdout,
    )
    return EXIT_INVALID if bad else EXIT_OK


def _cmd_list(args: argparse.Namespace) -> int:
    from bench.scenario import validate_paths

    v = validate_paths(args.paths or ["scenarios"], _overrides(args.param))
    rows = [("id", "name", "file", "proves")]
    for s in v.scenarios:
        proves = " ".join(s.description.split())
        rows.append((s.full_id, s.name, f"{s.path}:{s.line}", proves))
    widths = [max(len(r[i]) for r in rows) for i in range(3)]
    for r in rows:
        cells = [f"{c:<{w}}" for c, w in zip(r, widths, strict=False)]
        print("  ".join([*cells, r[3]]).rstrip())
    for err in v.errors:
        print(err, file=sys.stderr)
    return EXIT_INVALID if v.errors else EXIT_OK


def _cmd_show(args: argparse.Namespace) -> int:
    from bench.report import exit_code, format_table, read_report, write_junit

    if args.html and len(args.dirs) > 1:
        raise InputError("--html (re)writes one directory's index.html: give one DIR")
    reports = [read_report(d) for d in args.dirs]
    report = reports[0] if len(reports) == 1 else _merged(reports)
    print(format_table(report))
    if args.html:
        from bench.report.html import write_index

        print(f"page: {write_index(args.dirs[0])}")
    junit = args.junit if args.junit is not None else ("junit.xml" if len(reports) > 1 else None)
    if junit is not None:
        print(f"junit: {write_junit(junit, report.results)}")
    rc = exit_code(report.results, finished=report.finished)
    if rc and not report.finished:
        unfinished = [str(r.path.parent) for r in reports if not r.finished]
        print(
            f"bench show: the run did not finish (cancelled or still running): "
            f"{', '.join(unfinished)}",
            file=sys.stderr,
        )
    return rc


def _merged(reports: list[Any]) -> Any:
    """Several reports (the shards of one campaign) as one, in the order given; a scenario in
    two of them is an input error naming both."""
    from bench.report.json_report import Report

    seen: dict[str, Path] = {}
    results = []
    for rep in reports:
        for r in rep.results:
            if r.name in seen:
                raise InputError(
                    f"scenario '{r.name}' is in two reports: {seen[r.name]} and {rep.path}"
                )
            seen[r.name] = rep.path
            results.append(r)
    plots = {k: v for rep in reports for k, v in rep.plots.items()}
    return Report(
        path=reports[0].path,
        results=tuple(results),
        finished=all(r.finished for r in reports),
        started_utc=min(r.started_utc for r in reports),
        updated_utc=max(r.updated_utc for r in reports),
        plots=plots,
    )


#: subcommands whose options are parsed by ``module.main(argv)`` (including their --help)
PASSTHROUGH = {
    "trace": ("bench.trace", "requirement -> checks -> verdict (exit 1: one unverified or failed)"),
    "can-budget": ("bench.canbus.budget", "print the bus-load budget message by message"),
    "vcan-up": ("bench.canbus.vcan", "bring up a SocketCAN vcan interface (needs root)"),
    "fuzz": ("bench.canbus.fuzz", "random and forged CAN frames against the reference controller"),
    "mutate": ("bench.mutate.cli", "mutation testing: mutants of the firmware vs the suite"),
    "faulty": ("bench.mutate.faulty", "the faulty firmwares against the suite: each must fail"),
}


def _cmd_firmware(args: argparse.Namespace) -> int:
    """A lockstep firmware standalone on a bus, on the wall clock, until Ctrl-C."""
    from bench.canbus import BenchClock, open_bus
    from bench.canbus.binding import load_binding
    from bench.device import load_device
    from bench.firmware import FirmwareContext, FirmwareDied, is_lockstep, make_firmware
    from bench.firmware.api import run_on_wall_clock

    _check_firmware_spec(args.firmware)
    _check_bus_spec(args.bus)
    if not is_lockstep(args.firmware):
        raise InputError(f"--firmware {args.firmware}: runs on its own; nothing to start here")
    if args.duration is not None and not (args.duration >= 0 and args.duration < float("inf")):
        raise InputError(f"--duration {args.duration}: expected a number of seconds >= 0")
    device = load_device(args.device, args.patient)
    binding = load_binding(args.binding)
    clock = BenchClock()
    fw = make_firmware(args.firmware, FirmwareContext(args.bus, clock, binding, device, open_bus))
    ctrl = getattr(fw, "controller", None)
    if args.status_timeout_ms is not None and ctrl is not None:
        ctrl.cfg.status_timeout_s = args.status_timeout_ms / 1000.0
    print(f"firmware {args.firmware} on {args.bus} (period {fw.period_s * 1000:g} ms)", flush=True)
    rc = EXIT_OK
    n_late, worst_late = 0, 0.0  # a process may run for days: a count, not a list

    def on_late(t_s: float, late_s: float) -> None:
        """The host did not run this process in time: say so (a bench judging the frames sees
        them late by as much), the first LATE_PRINTED times."""
        nonlocal n_late, worst_late
        n_late, worst_late = n_late + 1, max(worst_late, late_s)
        if n_late <= LATE_PRINTED:
            more = " (later ones are counted at the end)" if n_late == LATE_PRINTED else ""
            print(f"firmware: late: the cycle due at t={t_s:.3f} s ran {late_s * 1e3:.1f} ms "
                  f"late (the host did not run this process in time){more}",
                  flush=True)  # fmt: skip

    try:
        run_on_wall_clock(fw, clock, args.duration, on_late)
    except KeyboardInterrupt:
        print("firmware: interrupted")
    except FirmwareDied as exc:
        print(f"firmware: died: {exc.reason}", file=sys.stderr)
        rc = EXIT_FAILED
    finally:
        fw.close()
    if n_late:
        print(f"firmware: {n_late} cycle(s) ran more than half a period late, the worst "
              f"{worst_late * 1e3:.1f} ms")  # fmt: skip
    if ctrl is not None:
        print(f"firmware: stopped in {ctrl.state.name} (fault {ctrl.sm.fault.name})")
    return rc


#: how many late cycles ``bench firmware`` prints one by one
LATE_PRINTED = 20


def _binding_file(raw: str | None) -> Path | None:
    """``--binding FILE``: loaded once here, so a bad file is one line and exit 2."""
    if raw is None:
        return None
    from bench.canbus.binding import load_binding

    try:
        load_binding(raw)
    except InputError:
        raise
    except BenchError as exc:
        raise InputError(f"--binding {raw}: {exc}") from None
    return Path(raw)


def _check_firmware_spec(spec: str | None) -> None:
    from bench.firmware import spec_problem

    if spec is not None:
        problem = spec_problem(spec)
        if problem:
            raise InputError(f"--firmware: {problem}")
        kind, _, arg = spec.strip().partition(":")
        if kind == "sil" and not Path(arg).is_file():
            raise InputError(
                f"--firmware {spec}: no such file '{arg}' (sil: takes a C firmware built as a "
                "shared library with bench_fw.h)"
            )
        if kind == "python":
            import importlib.util

            module = arg.rpartition(":")[0] or arg
            try:
                found = importlib.util.find_spec(module) is not None
            except (ImportError, ValueError):
                found = False
            if not found:
                raise InputError(f"--firmware {spec}: no Python module '{module}'")


def _cmd_include_dir(args: argparse.Namespace) -> int:
    """Where ``bench_fw.h`` is: ``cc -I"$(bench include-dir)" ...``."""
    from bench.firmware.sil import include_dir

    print(include_dir())
    return EXIT_OK


def _firmware_help(external: bool = True) -> str:
    from bench.firmware import firmware_names

    names = [n for n in firmware_names() if external or n != "external"]
    faulty = [n for n in names if n.startswith("faulty:")]
    plain = [n for n in names if not n.startswith("faulty:") and ":" not in n]
    return (
        f"{' | '.join(plain)} (default reference), python:module:factory or sil:PATH; "
        f"the faulty firmwares (one deliberate bug each): {', '.join(faulty)}"
    )


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="bench", description=__doc__, epilog=EXIT_CODES)
    parser.add_argument("-v", "--verbose", action="store_true", help="debug logging")
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("perf", help="run a benchmark and print its figures")
    p.add_argument("target", choices=_perf_targets())
    p.add_argument("rest", nargs=argparse.REMAINDER, help="options of the benchmark")
    p.set_defaults(func=_cmd_perf)

    for name, (_, text) in PASSTHROUGH.items():
        sub.add_parser(name, help=text, add_help=False)  # parsed by the module, see main()

    p = sub.add_parser(
        "run",
        help="run scenarios and write a report (exit 0 passed, 1 failed, 2 invalid input)",
        description="Run scenarios against a firmware and write a report directory.",
        epilog=EXIT_CODES,
    )
    p.add_argument("paths", nargs="+", help="scenario files or directories")
    p.add_argument("--bus", default=None, help="bus spec (default: the scenario's, 'virtual')")
    p.add_argument("--firmware", default=None, metavar="SPEC", help=_firmware_help())
    p.add_argument("--clock", choices=("virtual", "realtime"), default=None)
    p.add_argument(
        "--seed", type=_seed, default=None, help=f"override the scenarios' seeds (0..{MAX_SEED})"
    )
    p.add_argument("--report", default="reports", help="report directory (default: reports)")
    p.add_argument(
        "--binding",
        default=None,
        metavar="FILE",
        help="protocol binding YAML for every scenario (your own DBC; default: the scenario's "
        "binding: key, else the shipped one)",
    )
    p.add_argument(
        "--max-sim-s",
        type=_positive_s,
        default=None,
        metavar="S",
        help=f"the longest timeout_s a scenario may have (default {limits.MAX_SIM_S:g} s of "
        "simulated time)",
    )
    p.add_argument("--gui", action="store_true", help="show the PyBullet GUI (needs a display)")
    p.add_argument(
        "--video",
        choices=("none", "failed", "all"),
        default="failed",
        help="replays of the machine in index.html: round each failed check (default), "
        "whole scenarios, or none",
    )
    p.add_argument(
        "-q", "--quiet", action="store_true", help="no progress (bars, or lines in a CI log)"
    )
    p.add_argument("-p", "--param", action="append", default=[], metavar="NAME=VALUE")
    p.add_argument(
        "-j",
        "--jobs",
        type=int,
        default=None,
        metavar="N",
        help=f"scenarios run at once, in worker processes (default: ${JOBS_ENV}, else one per "
        "core; -j 1: one after the other in this process; scenarios on a real bus or with an "
        "external firmware always go one by one); the output, the report and the exit code are "
        "those of a run one after the other",
    )
    p.add_argument(
        "--shard",
        default=None,
        metavar="K/N",
        help="run only the K-th of N shares of the scenarios (a stable split by their order, "
        "for a CI matrix; bench show DIR1 DIR2 ... merges the shards' reports)",
    )
    p.add_argument(
        "--executor",
        default=None,
        metavar="SPEC",
        help="where the scenarios run: local (default, a pool of -j worker processes), serial, "
        "or dask://HOST:PORT (the workers of a dask.distributed scheduler; pip install "
        "'crawl-bench[campaign]')",
    )
    p.set_defaults(func=_cmd_run)

    p = sub.add_parser(
        "firmware",
        help="run a firmware standalone on a bus (wall clock)",
        description="Run a lockstep firmware standalone on a bus, on the wall clock.",
        epilog="exit codes: 0 stopped (Ctrl-C or --duration), 1 the firmware died, 2 invalid input",
    )
    p.add_argument("--bus", default="virtual", help="bus spec (virtual[:ch], socketcan:vcan0, ...)")
    p.add_argument(
        "--firmware", default="reference", metavar="SPEC", help=_firmware_help(external=False)
    )
    p.add_argument("--device", default=None, help="device YAML (default: the reference machine)")
    p.add_argument("--patient", default=None, help="patient file or shipped patient name")
    p.add_argument("--binding", default=None, help="protocol binding YAML (default: shipped)")
    p.add_argument("--duration", type=float, default=None, help="stop after this many seconds")
    p.add_argument(
        "--status-timeout-ms",
        type=float,
        default=None,
        help="drive status deadline (default 50 ms; raise it on a heavily loaded host)",
    )
    p.set_defaults(func=_cmd_firmware)

    p = sub.add_parser("device", help="load and summarise a device description")
    p.add_argument("--device", default=None, help="device YAML (default: the reference machine)")
    p.add_argument("--patient", default=None, help="patient file or shipped patient name")
    p.set_defaults(func=_cmd_device)

    p = sub.add_parser(
        "validate",
        help="check scenario files (exit 0 all valid, 2 invalid; errors as file:line: key: msg)",
    )
    p.add_argument("paths", nargs="+", help="scenario files or directories")
    p.add_argument("-p", "--param", action="append", metavar="NAME=VALUE", help="override")
    p.set_defaults(func=_cmd_validate)

    p = sub.add_parser("list", help="the scenarios under PATHS, parametrisations expanded")
    p.add_argument("paths", nargs="*", help="scenario files or directories (default scenarios/)")
    p.add_argument("-p", "--param", action="append", metavar="NAME=VALUE", help="override")
    p.set_defaults(func=_cmd_list)

    p = sub.add_parser("include-dir", help="print the directory of bench_fw.h (C firmware API)")
    p.set_defaults(func=_cmd_include_dir)

    p = sub.add_parser(
        "show",
        help="summary table of report directories (several: merged, e.g. the shards of a run)",
        description="Summary of one report directory, or of several merged into one (the "
        "shards of a campaign): one table, one junit.xml, exit 1 if any scenario failed or did "
        "not run.",
        epilog=EXIT_CODES,
    )
    p.add_argument("dirs", nargs="+", metavar="DIR", help="report directories (with report.json)")
    p.add_argument(
        "--junit",
        default=None,
        metavar="FILE",
        help="write the (merged) junit.xml here (default with several DIRs: ./junit.xml)",
    )
    p.add_argument(
        "--html", action="store_true", help="also (re)write DIR/index.html from what is there"
    )
    p.set_defaults(func=_cmd_show)
    return parser


def _split_global(argv: list[str]) -> tuple[list[str], list[str]]:
    """``-v can-budget --dbc x`` -> (["-v"], ["can-budget", "--dbc", "x"])."""
    i = 0
    while i < len(argv) and argv[i] in ("-v", "--verbose"):
        i += 1
    return argv[:i], argv[i:]


#: the console's logging handler (quiet unless -v; ``bench run`` sends the details to bench.log)
_console: logging.Handler | None = None


def _setup_logging(verbose: bool) -> None:
    global _console
    root = logging.getLogger()
    if _console is not None:
        root.removeHandler(_console)
    _console = logging.StreamHandler(sys.stderr)
    _console.setFormatter(logging.Formatter("%(levelname)s:%(name)s:%(message)s"))
    # without -v the console shows no log records: every outcome is said in the command's own
    # words (a verdict line, a one-line error); bench run keeps the records in DIR/bench.log
    _console.setLevel(logging.DEBUG if verbose else logging.CRITICAL + 1)
    root.addHandler(_console)
    root.setLevel(logging.DEBUG if verbose else logging.INFO)


class _RunLog(logging.FileHandler):
    """``DIR/bench.log``, counting the warnings it holds."""

    def __init__(self, path: Path, level: int) -> None:
        super().__init__(path, mode="w", encoding="utf-8")
        self.path = path
        self.warnings = 0
        self.setLevel(level)
        self.setFormatter(logging.Formatter("%(asctime)s %(levelname)s %(name)s: %(message)s"))

    def emit(self, record: logging.LogRecord) -> None:
        if record.levelno >= logging.WARNING:
            self.warnings += 1
        super().emit(record)


@contextlib.contextmanager
def run_log(directory: Path, verbose: bool) -> Iterator[_RunLog]:
    """The bench's log records of one run in ``DIR/bench.log`` (warnings, tracebacks)."""
    try:
        handler = _RunLog(directory / RUN_LOG, logging.DEBUG if verbose else logging.INFO)
    except OSError as exc:
        raise InputError(f"--report {directory}: cannot write {RUN_LOG}: {exc.strerror}") from None
    root = logging.getLogger()
    root.addHandler(handler)
    try:
        yield handler
    finally:
        root.removeHandler(handler)
        handler.close()


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    glob, rest = _split_global(list(argv))
    verbose = bool(glob)
    _setup_logging(verbose)
    try:
        if rest and rest[0] in PASSTHROUGH:
            rc: int = importlib.import_module(PASSTHROUGH[rest[0]][0]).main(rest[1:])
            return rc
        parser = build_parser()
        args = parser.parse_args(argv)
        rc = args.func(args)
        return rc
    except InputError as exc:
        print(f"error: {_one_line(exc)}", file=sys.stderr)
        return EXIT_INVALID
    except BenchError as exc:
        print(f"error: {_one_line(exc)}", file=sys.stderr)
        return EXIT_FAILED
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return EXIT_FAILED
    except Exception as exc:  # a bug of the bench: one line here, the traceback with -v
        if verbose:
            raise
        print(
            f"error: the bench failed: {type(exc).__name__}: {_one_line(exc)} "
            "(bench -v ... shows the traceback)",
            file=sys.stderr,
        )
        return EXIT_FAILED


def _one_line(exc: BaseException) -> str:
    return " ".join(str(exc).split())


if __name__ == "__main__":
    sys.exit(main())

"""The ``bench`` command line."""

from __future__ import annotations

import argparse
import importlib
import logging
import pkgutil
import sys
import time
from pathlib import Path
from typing import Any

import bench.perf
from bench.errors import BenchError, InputError

EXIT_OK, EXIT_FAILED, EXIT_INVALID = 0, 1, 2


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
    import yaml

    out: dict[str, Any] = {}
    for item in items or []:
        name, sep, value = item.partition("=")
        if not sep or not name.strip():
            raise InputError(f"-p {item!r}: expected NAME=VALUE")
        out[name.strip()] = yaml.safe_load(value)
    return out


class _Progress:
    """A one-line progress bar on stderr for runs longer than a few seconds of wall time."""

    def __init__(self, label: str, enabled: bool) -> None:
        self.label, self.enabled = label, enabled
        self.start = time.monotonic()
        self.shown = False
        self._last = 0.0

    def __call__(self, sim_s: float, limit_s: float) -> None:
        now = time.monotonic()
        if not self.enabled or now - self.start < 3.0 or now - self._last < 0.25:
            return
        self._last, self.shown = now, True
        frac = min(sim_s / limit_s, 1.0) if limit_s > 0 else 0.0
        bar = "#" * int(frac * 30)
        print(f"\r{self.label[:40]:40s} [{bar:30s}] {sim_s:6.1f} s sim, "
              f"{now - self.start:5.1f} s wall", end="", file=sys.stderr, flush=True)  # fmt: skip

    def done(self) -> None:
        if self.shown:
            print(file=sys.stderr)


def _cmd_run(args: argparse.Namespace) -> int:
    from bench.report import ReportWriter, format_table, read_report
    from bench.scenario import validate_paths
    from bench.scenario.runner import ScenarioRun

    _check_firmware_spec(args.firmware)
    v = validate_paths(args.paths, _overrides(args.param))
    for err in v.errors:
        print(err, file=sys.stderr)
    if v.errors:
        print(f"{len(v.errors)} invalid scenario file(s): nothing run", file=sys.stderr)
        return EXIT_INVALID
    if not v.scenarios:
        print("no scenarios found", file=sys.stderr)
        return EXIT_INVALID
    report_dir = Path(args.report)
    meta = {"bus": args.bus, "firmware": args.firmware, "clock": args.clock, "seed": args.seed}
    writer = ReportWriter(report_dir, meta={k: v for k, v in meta.items() if v is not None})
    results = []
    interrupted = False
    tty = sys.stderr.isatty()
    try:
        for scn in v.scenarios:
            bar = _Progress(scn.full_id, tty and not args.quiet)
            run = ScenarioRun(
                scn,
                bus=args.bus,
                firmware=args.firmware,
                clock=args.clock,
                seed=args.seed,
                report_dir=report_dir,
                progress=bar,
                gui=args.gui,
            )
            out = run.run()
            bar.done()
            writer.add(out.result, out.series)
            results.append(out.result)
            mark = "PASS" if out.result.passed else "FAIL"
            print(f"{mark} {out.result.name}  ({out.result.sim_time_s:.1f} s sim, "
                  f"{out.result.wall_time_s:.1f} s wall)")  # fmt: skip
            for c in out.result.failed_checks:
                where = f"{scn.path}:{c.line}" if c.line else str(scn.path)
                print(f"     {where}: {c.describe()}")
            if out.result.ended.value != "completed":
                print(f"     run {out.result.ended.value}: {out.result.error}")
                if out.result.ended.value == "interrupted" and "Ctrl-C" in out.result.error:
                    interrupted = True
                    break
    except KeyboardInterrupt:
        interrupted = True
    finally:
        writer.close(finished=not interrupted)
    print()
    print(format_table(read_report(report_dir)))
    print(f"report: {writer.json_path}, {writer.junit_path}")
    if interrupted:
        print("run interrupted: the report holds the scenarios finished so far", file=sys.stderr)
        return EXIT_FAILED
    return EXIT_OK if all(r.passed for r in results) else EXIT_FAILED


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
    from bench.report import exit_code, format_table, read_report

    report = read_report(args.dir)
    print(format_table(report))
    return exit_code(report.results)


#: subcommands whose options are parsed by ``module.main(argv)`` (including their --help)
PASSTHROUGH = {
    "can-budget": ("bench.canbus.budget", "print the bus-load budget message by message"),
    "vcan-up": ("bench.canbus.vcan", "bring up a SocketCAN vcan interface (needs root)"),
    "mutate": ("bench.mutate.cli", "mutation testing: mutants of the firmware vs the suite"),
}


def _cmd_firmware(args: argparse.Namespace) -> int:
    """A lockstep firmware standalone on a bus, on the wall clock, until Ctrl-C."""
    from bench.canbus import BenchClock, open_bus
    from bench.canbus.binding import load_binding
    from bench.device import load_device
    from bench.firmware import FirmwareContext, FirmwareDied, is_lockstep, make_firmware
    from bench.firmware.api import run_on_wall_clock

    _check_firmware_spec(args.firmware)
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
    try:
        run_on_wall_clock(fw, clock, args.duration)
    except KeyboardInterrupt:
        print("firmware: interrupted")
    except FirmwareDied as exc:
        print(f"firmware: died: {exc.reason}", file=sys.stderr)
        rc = EXIT_FAILED
    finally:
        fw.close()
    if ctrl is not None:
        print(f"firmware: stopped in {ctrl.state.name} (fault {ctrl.sm.fault.name})")
    return rc


def _check_firmware_spec(spec: str | None) -> None:
    from bench.firmware import spec_problem

    if spec is not None:
        problem = spec_problem(spec)
        if problem:
            raise InputError(f"--firmware: {problem}")


def _cmd_include_dir(args: argparse.Namespace) -> int:
    """Where ``bench_fw.h`` is: ``cc -I"$(bench include-dir)" ...``."""
    from bench.firmware.sil import include_dir

    print(include_dir())
    return EXIT_OK


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="bench", description=__doc__)
    parser.add_argument("-v", "--verbose", action="store_true", help="debug logging")
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("perf", help="run a benchmark and print its figures")
    p.add_argument("target", choices=_perf_targets())
    p.add_argument("rest", nargs=argparse.REMAINDER, help="options of the benchmark")
    p.set_defaults(func=_cmd_perf)

    for name, (_, text) in PASSTHROUGH.items():
        sub.add_parser(name, help=text, add_help=False)  # parsed by the module, see main()

    p = sub.add_parser("run", help="run scenarios and write a report (exit 0 passed, 1 failed)")
    p.add_argument("paths", nargs="+", help="scenario files or directories")
    p.add_argument("--bus", default=None, help="bus spec (default: the scenario's, 'virtual')")
    p.add_argument(
        "--firmware",
        default=None,
        metavar="SPEC",
        help="reference (default), external, faulty:KIND, python:module:factory or sil:PATH",
    )
    p.add_argument("--clock", choices=("virtual", "realtime"), default=None)
    p.add_argument("--seed", type=int, default=None, help="override the scenarios' seeds")
    p.add_argument("--report", default="reports", help="report directory (default: reports)")
    p.add_argument("--gui", action="store_true", help="show the PyBullet GUI (needs a display)")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    p.add_argument("-p", "--param", action="append", default=[], metavar="NAME=VALUE")
    p.set_defaults(func=_cmd_run)

    p = sub.add_parser("firmware", help="run a firmware standalone on a bus (wall clock)")
    p.add_argument("--bus", default="virtual", help="bus spec (virtual[:ch], socketcan:vcan0, ...)")
    p.add_argument(
        "--firmware",
        default="reference",
        metavar="SPEC",
        help="reference (default), faulty:KIND, python:module:factory or sil:PATH",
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

    p = sub.add_parser("show", help="summary table of a report directory")
    p.add_argument("dir", help="a report directory (with report.json)")
    p.set_defaults(func=_cmd_show)
    return parser


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if argv and argv[0] in PASSTHROUGH:
        rc: int = importlib.import_module(PASSTHROUGH[argv[0]][0]).main(argv[1:])
        return rc
    parser = build_parser()
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.DEBUG if args.verbose else logging.WARNING)
    try:
        rc = args.func(args)
        return rc
    except InputError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_INVALID
    except BenchError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_FAILED


if __name__ == "__main__":
    sys.exit(main())

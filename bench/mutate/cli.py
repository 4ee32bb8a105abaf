"""``bench mutate``: mutation testing of the suite (exit 0 rate met, 1 below, 2 bad input)."""

from __future__ import annotations

import argparse
import logging
import signal
import sys
from pathlib import Path

from bench.errors import BenchError, InputError
from bench.mutate.model import OPERATORS
from bench.mutate.pool import default_workers
from bench.mutate.session import EXIT_FAILED, EXIT_INVALID, Options, Session


def _rate(text: str) -> float:
    try:
        value = float(text.rstrip("%"))
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected a rate such as 0.8 or 80%, got {text!r}"
        ) from None
    if text.endswith("%") or value > 1.0:
        value /= 100.0
    if not 0.0 <= value <= 1.0:
        raise argparse.ArgumentTypeError(f"rate {text!r} outside 0..1 (or 0..100%)")
    return value


def _positive(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if n < 1:
        raise argparse.ArgumentTypeError(f"expected at least 1, got {n}")
    return n


def build_parser() -> argparse.ArgumentParser:
    ops = ", ".join(OPERATORS)
    p = argparse.ArgumentParser(
        prog="bench mutate",
        description="Mutate the firmware one small change at a time, run the scenario suite on "
        "each mutant (failfast, in a process pool) and write the kill matrix. "
        "Exit 0: the kill rate meets --min-rate; 1: below it; 2: bad input or a suite that "
        "fails on the unmutated firmware.",
    )
    p.add_argument(
        "--firmware",
        default="reference",
        metavar="SPEC",
        help="reference (Python mutants of bench/controller, the default) or sil:PATH "
        "(C mutants of --c-sources; PATH names the library --build makes)",
    )
    p.add_argument(
        "--suite",
        action="append",
        default=None,
        metavar="DIR",
        help="scenario files or directories (repeatable; default scenarios/)",
    )
    p.add_argument(
        "-j",
        "--jobs",
        type=_positive,
        default=None,
        help="worker processes (default: one per core)",
    )
    p.add_argument(
        "--max",
        dest="max_count",
        type=_positive,
        default=None,
        metavar="N",
        help="run at most N mutants (a sample shuffled by --seed)",
    )
    p.add_argument(
        "--report",
        default="reports/mutation",
        metavar="DIR",
        help="report directory (default: reports/mutation)",
    )
    p.add_argument(
        "--seed",
        type=int,
        default=0,
        help="order of the mutants (and of the --max sample); default 0",
    )
    p.add_argument(
        "--scenario-seed", type=int, default=None, help="override the scenarios' own seeds"
    )
    p.add_argument(
        "--only",
        action="append",
        default=[],
        metavar="ID",
        help="run only this mutant (repeatable)",
    )
    p.add_argument(
        "--operators",
        default=None,
        metavar="LIST",
        help=f"comma-separated operators (default all: {ops})",
    )
    p.add_argument(
        "--list",
        action="store_true",
        help="list the mutants (id, where, operator, change) and exit",
    )
    p.add_argument(
        "--min-rate",
        type=_rate,
        default=0.0,
        metavar="RATE",
        help="fail (exit 1) below this kill rate, e.g. 0.8 or 80%% (default 0)",
    )
    p.add_argument(
        "--equivalent",
        type=Path,
        default=None,
        metavar="YAML",
        help="reviewed equivalent mutants (default assets/mutation/equivalent.yaml)",
    )
    p.add_argument(
        "--costs",
        type=Path,
        default=None,
        metavar="REPORT",
        help="a previous report (dir or report.json) for the scenarios' costs",
    )
    p.add_argument(
        "--no-reach",
        action="store_true",
        help="run every scenario on every mutant, not only those reaching its code",
    )
    p.add_argument(
        "--time-limit",
        type=float,
        default=None,
        metavar="S",
        help="stop after S seconds of wall time and report the mutants judged so far (a sample: "
        "they start in an order shuffled by --seed; the few still running are left out)",
    )
    p.add_argument(
        "--resume",
        action="store_true",
        help="keep the verdicts already in the report's mutation.jsonl",
    )
    p.add_argument(
        "--budget-factor",
        type=float,
        default=None,
        metavar="X",
        help="a scenario's wall-clock budget is X times the reference's time plus "
        "the floor (default 3)",
    )
    p.add_argument(
        "--c-sources",
        nargs="+",
        type=Path,
        default=[],
        metavar="FILE",
        help="C sources to mutate (with --firmware sil:PATH)",
    )
    p.add_argument(
        "--build",
        default=None,
        metavar="CMD",
        help="shell command that builds the mutation library: {src} is the directory "
        "of the mutated sources, {out} the output directory, {include} the bench "
        "include directory",
    )
    p.add_argument(
        "--cflags",
        default="",
        metavar="FLAGS",
        help="preprocessor flags for cc -E of the C sources (e.g. '-Iinclude -DX')",
    )
    p.add_argument("-v", "--verbose", action="store_true", help="the workers' logging too")
    return p


def _list(opts: Options) -> int:
    from bench.mutate.session import prepare_target

    prep = prepare_target(opts)
    try:
        for m in prep.mutants:
            if opts.operators is not None and m.operator not in opts.operators:
                continue
            print(f"{m.id}\t{m.where}\t{m.operator}\t{m.original} -> {m.mutated}")
        n = sum(1 for m in prep.mutants if opts.operators is None or m.operator in opts.operators)
        print(f"{n} mutant(s)", file=sys.stderr)
    finally:
        prep.cleanup()
    return 0


def _terminate(signum: int, frame: object) -> None:
    raise KeyboardInterrupt  # a CI time-out: stop the workers, keep the journal


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(sys.argv[1:] if argv is None else argv)
    previous = signal.signal(signal.SIGTERM, _terminate)
    try:
        return _main(args)
    finally:
        signal.signal(signal.SIGTERM, previous)


def _main(args: argparse.Namespace) -> int:
    logging.basicConfig(level=logging.DEBUG if args.verbose else logging.WARNING)
    try:
        from bench.mutate.discover import parse_operators

        opts = Options(
            suite=args.suite or ["scenarios"],
            firmware=args.firmware,
            jobs=args.jobs or default_workers(),
            max_count=args.max_count,
            report_dir=Path(args.report),
            seed=args.seed,
            only=args.only,
            operators=parse_operators(args.operators),
            min_rate=args.min_rate,
            equivalent=args.equivalent,
            costs=args.costs,
            scenario_seed=args.scenario_seed,
            reach=not args.no_reach,
            resume=args.resume,
            time_limit_s=args.time_limit,
            c_sources=args.c_sources,
            build=args.build,
            cflags=args.cflags,
            verbose=args.verbose,
        )
        if args.budget_factor is not None:
            if not args.budget_factor >= 1.0:
                raise InputError(f"--budget-factor {args.budget_factor}: expected >= 1")
            opts.budget_factor = args.budget_factor
        if args.list:
            return _list(opts)
        return Session(opts).run()
    except InputError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_INVALID
    except BenchError as exc:
        from bench.mutate.session import SuiteFailsOnReference

        print(f"error: {exc}", file=sys.stderr)
        return EXIT_INVALID if isinstance(exc, SuiteFailsOnReference) else EXIT_FAILED
    except KeyboardInterrupt:
        print("bench mutate: interrupted; --resume continues from the journal", file=sys.stderr)
        return EXIT_FAILED


if __name__ == "__main__":
    sys.exit(main())

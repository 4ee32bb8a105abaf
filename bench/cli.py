"""The ``bench`` command line."""

from __future__ import annotations

import argparse
import importlib
import logging
import pkgutil
import sys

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


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="bench", description=__doc__)
    parser.add_argument("-v", "--verbose", action="store_true", help="debug logging")
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("perf", help="run a benchmark and print its figures")
    p.add_argument("target", choices=_perf_targets())
    p.add_argument("rest", nargs=argparse.REMAINDER, help="options of the benchmark")
    p.set_defaults(func=_cmd_perf)

    p = sub.add_parser("device", help="load and summarise a device description")
    p.add_argument("--device", default=None, help="device YAML (default: the reference machine)")
    p.add_argument("--patient", default=None, help="patient file or shipped patient name")
    p.set_defaults(func=_cmd_device)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.DEBUG if args.verbose else logging.WARNING)
    try:
        rc: int = args.func(args)
        return rc
    except InputError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_INVALID
    except BenchError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_FAILED


if __name__ == "__main__":
    sys.exit(main())

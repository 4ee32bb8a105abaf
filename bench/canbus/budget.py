"""Bus-load budget of a DBC at its GenMsgCycleTime cycle times (``bench can-budget``).

Every message's worst-case length (bit stuffing included, see :mod:`bench.canbus.load`) times
its rate, message by message, against the bitrate; exits 1 when the total is over the limit.
Messages without a cycle time are event-driven and listed apart (not in the total).
"""

from __future__ import annotations

import argparse
import math
import sys
from dataclasses import dataclass
from pathlib import Path

from bench import limits
from bench.canbus.codec import Codec
from bench.canbus.load import DEFAULT_BITRATE, frame_bits
from bench.errors import BenchError, InputError

DEFAULT_LIMIT = 0.50


@dataclass(frozen=True)
class BudgetLine:
    name: str
    frame_id: int
    dlc: int
    cycle_s: float | None
    bits: int
    bits_per_s: float
    sender: str


def budget(codec: Codec) -> list[BudgetLine]:
    """One line per message, highest priority (lowest id) first."""
    out = []
    for m in sorted(codec.messages, key=lambda m: m.frame_id):
        bits = frame_bits(m.dlc, m.dbc.is_extended_frame)
        rate = bits / m.cycle_s if m.cycle_s else 0.0
        out.append(
            BudgetLine(m.name, m.frame_id, m.dlc, m.cycle_s, bits, rate, ",".join(m.senders))
        )
    return out


def total_load(codec: Codec, bitrate: int = DEFAULT_BITRATE) -> float:
    return sum(line.bits_per_s for line in budget(codec)) / bitrate


def _bitrate(text: str) -> int:
    try:
        n = int(text, 10)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number of bit/s") from None
    if not 1_000 <= n <= 10_000_000:
        raise argparse.ArgumentTypeError(f"{n} bit/s is outside 1000 .. 10000000")
    return n


def _percent(text: str) -> float:
    try:
        x = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not (math.isfinite(x) and 0 < x <= 100):
        raise argparse.ArgumentTypeError(f"{text!r}: expected a percentage > 0 and <= 100")
    return x


def load_codec(path: str | None) -> Codec:
    """The DBC to budget; a missing, oversized or unreadable file, or one with no cycle time
    at all (a truncated file loses its attribute section), is an input error naming it."""
    if path is not None:
        p = Path(path)
        if not p.is_file():
            what = "is a directory" if p.is_dir() else "not found"
            raise InputError(f"DBC file {what}", path=path)
        size = p.stat().st_size
        if size > limits.MAX_FILE_BYTES:
            raise InputError(
                f"DBC of {size} bytes is over the limit of {limits.MAX_FILE_BYTES}", path=path
            )
    try:
        codec = Codec(path)
    except InputError:
        raise
    except BenchError as exc:
        text = " ".join(str(exc).split())
        prefix = f"{path}: "
        text = text[len(prefix) :] if text.startswith(prefix) else text
        if len(text) > 200:  # cantools quotes the offending text: a binary file is all of it
            text = text[:200] + "..."
        raise InputError(text, path) from None
    if not codec.messages:
        raise InputError("the DBC defines no message", path=str(codec.path))
    if not any(m.cycle_s for m in codec.messages):
        raise InputError(
            "no message has a cycle time (GenMsgCycleTime): nothing to budget "
            "(a truncated DBC loses its BA_ attribute lines)",
            path=str(codec.path),
        )
    return codec


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(
        prog="bench can-budget",
        description=__doc__.splitlines()[0],
        epilog="exit codes: 0 within the limit, 1 over it, 2 invalid input",
    )
    p.add_argument("--dbc", default=None, help="DBC file (default: assets/trainer.dbc)")
    p.add_argument(
        "--bitrate", type=_bitrate, default=DEFAULT_BITRATE, help="bit/s (default 1000000)"
    )
    p.add_argument(
        "--limit",
        type=_percent,
        default=DEFAULT_LIMIT * 100,
        help="maximum allowed load in percent (default 50)",
    )
    args = p.parse_args(argv)
    try:
        codec = load_codec(args.dbc)
    except InputError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    lines = budget(codec)
    print(f"bus-load budget of {codec.path}, protocol {'.'.join(map(str, codec.protocol_version))}")
    print(f"bitrate {args.bitrate} bit/s, worst-case bit stuffing, 11-bit ids\n")
    print(
        f"{'id':>5}  {'message':<26} {'sender':<16} {'dlc':>3} {'cycle':>8} {'bits':>5} "
        f"{'bit/s':>9} {'load':>7}"
    )
    total = 0.0
    for ln in lines:
        cyc = f"{ln.cycle_s * 1000:g} ms" if ln.cycle_s else "event"
        share = ln.bits_per_s / args.bitrate
        total += ln.bits_per_s
        print(
            f"0x{ln.frame_id:03X}  {ln.name:<26} {ln.sender:<16} {ln.dlc:>3} {cyc:>8} "
            f"{ln.bits:>5} {ln.bits_per_s:>9.0f} {share * 100:>6.2f}%"
        )
    load = total / args.bitrate
    n_cyclic = sum(1 for ln in lines if ln.cycle_s)
    verdict = "OK" if load * 100 <= args.limit else "OVER BUDGET"
    print(
        f"\ntotal {n_cyclic} cyclic messages: {total:.0f} bit/s = {load * 100:.2f} % "
        f"of {args.bitrate} bit/s (limit {args.limit:g} %): {verdict}"
    )
    events = [ln.name for ln in lines if not ln.cycle_s]
    if events:
        print(f"event-driven, not in the total: {', '.join(events)}")
    return 0 if load * 100 <= args.limit else 1


if __name__ == "__main__":
    sys.exit(main())

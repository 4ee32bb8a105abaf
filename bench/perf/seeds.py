"""``bench perf seeds REPORT_DIR...``: does the reference pass on every seed, and by how much?

A scenario's seed draws the plant's random parts (the handle force sensors' noise). Run the
same scenarios once per seed, each into its own report directory, then read them together::

    for s in $(seq 0 19); do bench run PATHS --seed $s --report rep/seeds/$s -q; done
    bench perf seeds rep/seeds/*

Prints, per scenario item, on how many seeds it passed and, for each check whose value the seed
moves, its spread over the seeds and the worst against its limit (what margin the limit leaves
above the noise floor).
Exit 0 when every item passed on every seed, 1 when one failed, 2 for unreadable input.
"""

from __future__ import annotations

import argparse
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any


@dataclass
class Item:
    """One scenario item (name and parameters) over the seeds."""

    key: str
    seeds: dict[int, bool] = field(default_factory=dict)
    #: check name -> (worst value, its limit, unit, the seed it came from)
    worst: dict[str, tuple[float, float, str, int]] = field(default_factory=dict)
    #: check name -> its values over the seeds
    values: dict[str, list[float]] = field(default_factory=dict)
    failures: list[str] = field(default_factory=list)


def _key(sc: dict[str, Any]) -> str:
    params = sc.get("params") or {}
    inside = ",".join(f"{k}={v}" for k, v in sorted(params.items()))
    return f"{sc.get('name', '?')}[{inside}]" if inside else str(sc.get("name", "?"))


def _fraction(value: float, limit: float) -> float:
    """How much of its limit a value uses (the worst seed has the largest)."""
    if limit == 0:
        return 0.0 if value == 0 else math.inf
    return value / limit


def collect(report_dirs: list[Path]) -> dict[str, Item]:
    items: dict[str, Item] = {}
    for d in report_dirs:
        rep = json.loads((d / "report.json").read_text(encoding="utf-8"))
        for sc in rep.get("scenarios", []):
            item = items.setdefault(_key(sc), Item(_key(sc)))
            seed = int(sc.get("seed") or 0)
            item.seeds[seed] = bool(sc.get("passed"))
            if not sc.get("passed"):
                bad = [c["name"] for c in sc.get("checks", []) if c.get("verdict") == "fail"]
                item.failures.append(f"seed {seed}: {', '.join(bad) or sc.get('error') or '?'}")
            for c in sc.get("checks", []):
                v, lim = c.get("value"), c.get("limit")
                if not isinstance(v, (int, float)) or not isinstance(lim, (int, float)):
                    continue
                item.values.setdefault(c["name"], []).append(float(v))
                old = item.worst.get(c["name"])
                if old is None or _fraction(abs(v), abs(lim)) > _fraction(abs(old[0]), abs(old[1])):
                    item.worst[c["name"]] = (float(v), float(lim), str(c.get("unit", "")), seed)
    return items


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(prog="bench perf seeds", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)  # fmt: skip
    ap.add_argument("report_dirs", type=Path, nargs="+", help="one report directory per seed")
    ap.add_argument("--checks", default="", help="comma-separated check names to list (default: "
                    "every check whose value differs between seeds)")  # fmt: skip
    args = ap.parse_args(argv)
    for d in args.report_dirs:
        if not (d / "report.json").is_file():
            print(f"{d}: no report.json (bench run PATHS --seed S --report {d})")
            return 2
    items = collect(args.report_dirs)
    if not items:
        print("no scenario runs in " + ", ".join(map(str, args.report_dirs)))
        return 2
    wanted = {c for c in args.checks.split(",") if c}
    all_seeds = sorted({s for it in items.values() for s in it.seeds})
    print(f"{len(items)} item(s) on {len(all_seeds)} seed(s) ({all_seeds[0]}..{all_seeds[-1]})")
    failed = 0
    for it in sorted(items.values(), key=lambda i: i.key):
        ok = sum(it.seeds.values())
        failed += ok < len(it.seeds)
        print(f"{it.key}: passed on {ok}/{len(it.seeds)} seeds")
        for f in it.failures:
            print(f"    FAIL {f}")
        for name, (v, lim, unit, seed) in sorted(it.worst.items()):
            vals = it.values[name]
            if (wanted and name not in wanted) or (not wanted and max(vals) == min(vals)):
                continue
            print(
                f"    {name}: {min(vals):.4g}..{max(vals):.4g} {unit}, worst {v:.4g} (seed "
                f"{seed}) of the limit {lim:g} ({100 * _fraction(abs(v), abs(lim)):.0f} %)"
            )
    print(f"{len(items) - failed}/{len(items)} item(s) passed on every seed")
    return 1 if failed else 0

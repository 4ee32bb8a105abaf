"""Real-time factor of a scenario run as ``bench run`` runs it, and where the wall time went.

``bench perf scenario [FILE] [--report DIR] [--loop-seconds S] [--baseline CHECKOUT]`` runs the
scenario (default ``scenarios/passive_sync.yaml``) through the path ``bench run`` takes for each
scenario (:func:`bench.campaign.run_item`, then the report writer): the CAN log, the run record,
the plots and the report files. It prints the simulated time over the wall time, with and
without the report files, and how the wall time splits: boot (composing the rig: URDF, world,
nodes, firmware), loop (the steps, less what follows), recording (the record's sampling and
frame taps), log writing (the CAN log), judging, saving (the record), plots, report files. Then
``bench perf loop`` runs in the same process, so both factors are measured side by side.

``--baseline CHECKOUT`` runs ``bench run FILE`` of another checkout (its ``.venv``, e.g. the
revision before a change, built the same way) and of this one, each in a child process timed
the same way, and prints both factors side by side.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from bench import _compiled

DEFAULT = "scenarios/passive_sync.yaml"
TARGET = 15.0
#: the parts of the wall time, in the order they happen, with their labels
PARTS = (
    ("boot", "boot"),
    ("loop", "loop"),
    ("recording", "recording"),
    ("log_writing", "log writing"),
    ("judging", "judging"),
    ("saving", "saving"),
    ("plots", "plots"),
    ("report_files", "report files"),
)


def measure(path: str, report_dir: Path) -> dict[str, Any]:
    """Run the scenario file's first scenario as ``bench run`` does; its figures."""
    from bench.campaign import RunOptions, items_of, run_item
    from bench.report import ReportWriter
    from bench.scenario import validate_paths

    wall0, cpu0 = time.perf_counter(), time.process_time()
    v = validate_paths([path])
    if v.errors or not v.scenarios:
        raise SystemExit(f"bench perf scenario: {v.errors[0] if v.errors else 'no scenario'}")
    scn = v.scenarios[0]
    writer = ReportWriter(report_dir, meta={}, video="failed")
    writer.plan([scn])
    item = items_of([scn])[0]
    t_run = time.perf_counter()
    out = run_item(item, RunOptions(settings=writer.settings), report_dir, scenario=scn)
    writer.add_rendered(out.result, out.rendered)
    writer.close()
    wall, cpu = time.perf_counter() - wall0, time.process_time() - cpu0
    timings = dict(out.timings)
    # drawing the page section plus rewriting report.json, junit.xml and index.html
    timings["report_files"] = out.rendered.timings.get("report_files", 0.0)
    timings["load"] = t_run - wall0
    r = out.result
    return {
        "name": r.name,
        "sim_s": r.sim_time_s,
        "wall_s": wall,
        "cpu_s": cpu,
        "run_wall_s": r.wall_time_s,
        "verdict": "PASS" if r.passed else "FAIL",
        "timings": timings,
        "files": sorted(p.name for p in report_dir.iterdir()),
    }


def _child_run(python: str, cwd: str, path: str) -> dict[str, float]:
    """``bench run PATH`` of the checkout ``cwd`` (its interpreter ``python``), timed from the
    call of ``bench.cli.main`` to its return, in a fresh process; (sim s, wall s)."""
    with tempfile.TemporaryDirectory(prefix="bench-perf-") as tmp:
        code = (
            "import json, sys, time\n"
            "from bench.cli import main\n"
            "t = time.perf_counter()\n"
            f"rc = main(['run', {path!r}, '--report', {tmp!r}, '-q'])\n"
            "wall = time.perf_counter() - t\n"
            f"data = json.load(open({tmp!r} + '/report.json'))\n"
            "sim = sum(s['sim_time_s'] for s in data['scenarios'])\n"
            "print('FIGURES', json.dumps({'sim_s': sim, 'wall_s': wall, 'rc': rc}))\n"
        )
        env = dict(os.environ, BENCH_JOBS="1")
        env.pop(_compiled.PURE_ENV, None)
        p = subprocess.run(
            [python, "-c", code], cwd=cwd, env=env, capture_output=True, text=True, check=False
        )
        line = next((x for x in p.stdout.splitlines() if x.startswith("FIGURES ")), None)
        if line is None:
            raise SystemExit(f"bench perf scenario: the run in {cwd} failed:\n{p.stderr[-2000:]}")
        figures: dict[str, float] = json.loads(line.split(" ", 1)[1])
        return figures


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(prog="bench perf scenario", description=__doc__)
    ap.add_argument("file", nargs="?", default=DEFAULT, help=f"scenario file (default {DEFAULT})")
    ap.add_argument("--report", default=None, help="report directory (default: a temporary one)")
    ap.add_argument(
        "--loop-seconds", type=float, default=60.0, help="crawl time of bench perf loop"
    )
    ap.add_argument(
        "--baseline",
        default=None,
        metavar="CHECKOUT",
        help="also time bench run of this checkout (its .venv) and of this one, side by side",
    )
    args = ap.parse_args(argv)
    from bench.perf.loop import session

    print(f"hot path: {_compiled.status()}")
    with tempfile.TemporaryDirectory(prefix="bench-perf-") as tmp:
        report_dir = Path(args.report) if args.report else Path(tmp)
        m = measure(args.file, report_dir)
    sim, wall = float(m["sim_s"]), float(m["wall_s"])
    t: dict[str, float] = m["timings"]
    print(
        f"scenario {m['name']} ({m['verdict']}): {sim:.1f} s simulated in {wall:.2f} s wall "
        f"with the full report: real-time factor {sim / wall:.2f}x   target >= {TARGET:g}x"
    )
    print(
        f"  the run alone (bench run's verdict line): {float(m['run_wall_s']):.2f} s wall, "
        f"{sim / float(m['run_wall_s']):.2f}x"
    )
    cpu = float(m["cpu_s"])
    print(
        f"  this process had a CPU for {cpu:.2f} s of the {wall:.2f} s ({sim / cpu:.2f}x of "
        "simulated time per CPU second; on a machine shared with other work the wall time is "
        "the longer)"
    )
    print("  where the wall time went:")
    parts = [("load", "loading the scenario"), *PARTS]
    for key, label in parts:
        x = t.get(key, 0.0)
        print(f"    {label:22s} {x:6.2f} s  {100.0 * x / wall:5.1f} %")
    rest = wall - sum(t.get(k, 0.0) for k, _ in parts)
    print(f"    {'other':22s} {rest:6.2f} s  {100.0 * rest / wall:5.1f} %")
    r = session(args.loop_seconds)
    print(
        f"bench perf loop, same run: {float(r['sim_s']):.1f} s simulated in "
        f"{float(r['wall_s']):.2f} s wall: {float(r['rtf']):.2f}x (no record, no log, no judging)"
    )
    print(
        f"side by side: scenario with its report {sim / wall:.2f}x | bench perf loop "
        f"{float(r['rtf']):.2f}x"
    )
    if args.baseline:
        base = Path(args.baseline).resolve()
        python = base / ".venv" / "bin" / "python"
        if not python.is_file():
            raise SystemExit(f"bench perf scenario: no {python} (a venv of the baseline checkout)")
        here = Path(__file__).resolve().parents[2]
        target = str(Path(args.file).resolve())
        b = _child_run(str(python), str(base), target)
        h = _child_run(sys.executable, str(here), target)
        print("bench run, each in a fresh process (import to report written):")
        for label, f in (("baseline " + str(args.baseline), b), ("this tree", h)):
            print(
                f"  {label:40s} {f['sim_s']:.1f} s simulated in {f['wall_s']:.2f} s wall: "
                f"{f['sim_s'] / f['wall_s']:.2f}x (exit {int(f['rc'])})"
            )
        print(f"  speed-up: {b['wall_s'] / h['wall_s']:.2f}x")
    return 0

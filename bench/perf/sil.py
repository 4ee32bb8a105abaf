"""The C firmware in the loop next to the reference controller, in one run.

``bench perf sil [--lib PATH] [--scenario FILE] [--seconds S]``:

1. runs the scenario (default ``scenarios/passive_sync.yaml``) once with the reference
   controller and twice with the C library (``sil:PATH``, default the example firmware's
   ``examples/c_firmware/build/libtrainer_fw.so``; build it with ``make -C examples/c_firmware``)
   and prints each run's real-time factor, whether it passed, and the SHA-256 of the CAN logs
   (the two C runs must agree; they agree with the reference when the firmware sends the same
   frames);
2. times one control step of each firmware in a crawl session of ``--seconds`` of bench time
   (boot, setup, start): the mean wall time of ``Firmware.step``, which for ``sil:`` is one
   round trip to the child process with the firmware's own work inside it.
"""

from __future__ import annotations

import argparse
import hashlib
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from bench import _compiled
from bench.protocol import Command, Mode, State

ROOT = Path(__file__).resolve().parents[2]
DEFAULT_LIB = ROOT / "examples" / "c_firmware" / "build" / "libtrainer_fw.so"
DEFAULT_SCENARIO = ROOT / "scenarios" / "passive_sync.yaml"


def run_scenario_file(path: Path, firmware: str, report: Path) -> dict[str, Any]:
    """One run of the scenario file's first scenario; its figures."""
    from bench.scenario import load_scenario
    from bench.scenario.runner import ScenarioRun

    scenario = load_scenario(path)[0]
    out = ScenarioRun(scenario, firmware=firmware, report_dir=report).run()
    r = out.result
    digest = hashlib.sha256(out.log_path.read_bytes()).hexdigest() if out.log_path else "-"
    return {
        "passed": r.passed,
        "sim_s": r.sim_time_s,
        "wall_s": r.wall_time_s,
        "rtf": r.sim_time_s / r.wall_time_s if r.wall_time_s > 0 else float("nan"),
        "sha256": digest,
        "error": r.error,
    }


def step_times(firmware: str, seconds: float) -> dict[str, float]:
    """Boot, setup and ``seconds`` of passive synchronous crawl; the firmware's step times."""
    from bench.rig import BenchRig

    with BenchRig(firmware=firmware) as rig:
        wall: list[float] = []
        inner: Callable[[], None] = rig.firmware.step

        def timed() -> None:
            t0 = time.perf_counter()
            inner()
            wall.append(time.perf_counter() - t0)

        rig.firmware.step = timed  # type: ignore[method-assign]
        state = rig.hmi.view

        def reached(s: State) -> Callable[[], bool]:
            return lambda: state.state_t is not None and state.state == int(s)

        rig.run_until(reached(State.IDLE), 20.0, "boot")
        rig.send_hmi(Command.SETUP)
        rig.run_until(reached(State.READY), 60.0, "setup")
        rig.send_hmi(Command.START, mode=int(Mode.PASSIVE_SYNC), repetitions=0)
        wall.clear()
        fw: Any = rig.firmware
        inside0 = getattr(fw, "library_wall_s", None)
        rig.run_for(seconds)
        wall.sort()
        n = len(wall)
        out = {
            "steps": n,
            "mean_us": 1e6 * sum(wall) / n,
            "median_us": 1e6 * wall[n // 2],
            "p99_us": 1e6 * wall[min(n - 1, int(0.99 * n))],
        }
        if inside0 is not None:
            out["library_us"] = 1e6 * (fw.library_wall_s - inside0) / n
        return out


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(prog="bench perf sil", description=__doc__.split("\n\n")[0])
    ap.add_argument("--lib", type=Path, default=DEFAULT_LIB, help="the C firmware library")
    ap.add_argument("--scenario", type=Path, default=DEFAULT_SCENARIO, help="a scenario file")
    ap.add_argument("--seconds", type=float, default=20.0, help="crawl time of the step timing")
    args = ap.parse_args(argv)
    if not args.lib.is_file():
        print(f"no library at {args.lib}: build it with 'make -C examples/c_firmware'")
        return 2
    sil = f"sil:{args.lib}"
    print(f"hot path: {_compiled.status()}")
    print(f"scenario {args.scenario.name}; C firmware {args.lib}")
    with tempfile.TemporaryDirectory(prefix="bench-perf-sil-") as tmp:
        runs = [
            ("reference", run_scenario_file(args.scenario, "reference", Path(tmp) / "ref")),
            ("C library, run 1", run_scenario_file(args.scenario, sil, Path(tmp) / "c1")),
            ("C library, run 2", run_scenario_file(args.scenario, sil, Path(tmp) / "c2")),
        ]
    for label, r in runs:
        verdict = "PASS" if r["passed"] else f"FAIL {r['error']}"
        print(f"{label:17s} {r['sim_s']:6.1f} s sim in {r['wall_s']:6.2f} s wall: "
              f"real-time factor {r['rtf']:5.2f}x  {verdict}")  # fmt: skip
    for label, r in runs:
        print(f"{label:17s} CAN log SHA-256 {r['sha256']}")
    c1, c2 = runs[1][1]["sha256"], runs[2][1]["sha256"]
    print(f"C runs identical: {'yes' if c1 == c2 else 'NO'}; "
          f"same as the reference: {'yes' if c1 == runs[0][1]['sha256'] else 'no'}")  # fmt: skip
    print(f"step timing over {args.seconds:g} s of crawl (wall time per control step):")
    for label, fw in (("reference", "reference"), ("C library", sil)):
        t = step_times(fw, args.seconds)
        print(f"  {label:10s} {t['steps']:.0f} steps: median {t['median_us']:7.1f} us, "
              f"mean {t['mean_us']:7.1f} us, 99th percentile {t['p99_us']:7.1f} us")  # fmt: skip
        if "library_us" in t:
            print(f"  {'':10s} of which {t['library_us']:.1f} us a step on average in the library "
                  "(rx, step, tx calls); the rest is the pipe round trip and the bus")  # fmt: skip
    ok = all(r["passed"] for _, r in runs) and c1 == c2
    return 0 if ok else 1

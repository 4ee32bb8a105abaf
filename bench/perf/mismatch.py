"""``bench perf mismatch REPORT_DIR...``: how wrong may the entered limb lengths be?

Reads the run records of ``scenarios/patient_mismatch.yaml`` in a report directory (``bench run
scenarios/patient_mismatch.yaml --report REPORT_DIR``), prints one row per entry error and
writes ``REPORT_DIR/patient_mismatch.png``: against the entered forearm error (upper arm
entered right) and the entered upper arm error (forearm right), one curve per joint, the worst
over both sides of

- the IK error: |IK(measured handle pose, entered chain) - true joint| (REQ-KIN-001's quantity);
- how far the true joint left the prescribed range of motion (what the firmware cannot see);
- the peak overstretch: the true joint past its anatomical range (REQ-PAT-001's quantity),
  drawn signed, so a joint that stays inside shows its margin (< 0).
"""

from __future__ import annotations

import argparse
import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from bench.kinematics import ik
from bench.report.results import JOINT_NAMES
from bench.scenario.record import RunRecord

SCENARIO = "patient_mismatch"
LINKS = ("forearm_mm", "upper_arm_mm")
DEG = 180.0 / math.pi


@dataclass(frozen=True)
class Point:
    """One run: its entry errors (mm) and the worst per joint over both sides (deg)."""

    forearm_mm: float
    upper_arm_mm: float
    ik_error_deg: tuple[float, float, float]
    beyond_rom_deg: tuple[float, float, float]
    overstretch_deg: tuple[float, float, float]  # signed: < 0 inside by, > 0 past
    passed: bool


def measure(record: RunRecord) -> tuple[list[float], list[float], list[float]]:
    """IK error, past the ROM and signed overstretch per joint (deg), worst over both sides."""
    ik_err, rom, over = [0.0] * 3, [-math.inf] * 3, [-math.inf] * 3
    allowed = record.limits.allowed_rad
    anat = record.anatomical_range_rad
    for s in record.sides.values():
        ok = np.isfinite(s.handle_pose).all(axis=1) & np.isfinite(s.q_meas_rad).all(axis=1)
        if not ok.any():
            continue
        q = s.q_meas_rad[ok]
        err = np.abs(ik(record.arm, s.handle_pose[ok]).q - q)
        for j in range(3):
            ik_err[j] = max(ik_err[j], float(err[:, j].max()) * DEG)
            out = np.maximum(allowed[j, 0] - q[:, j], q[:, j] - allowed[j, 1]).max()
            rom[j] = max(rom[j], max(float(out), 0.0) * DEG)
            past = np.maximum(anat[j, 0] - q[:, j], q[:, j] - anat[j, 1]).max()
            over[j] = max(over[j], float(past) * DEG)
    return ik_err, rom, over


def points(report_dir: Path) -> list[Point]:
    """Every completed patient_mismatch run of the report directory, sorted by entry error."""
    rep = json.loads((report_dir / "report.json").read_text(encoding="utf-8"))
    out = []
    for sc in rep.get("scenarios", []):
        params = sc.get("params") or {}
        if not sc.get("name", "").startswith(SCENARIO) or not all(k in params for k in LINKS):
            continue
        files = (sc.get("files") or {}).get("record") or []
        if sc.get("ended") != "completed" or not files or not (report_dir / files[0]).is_file():
            continue
        rec = RunRecord.load(report_dir / files[0])
        ik_err, rom, over = measure(rec)
        out.append(
            Point(
                float(params["forearm_mm"]),
                float(params["upper_arm_mm"]),
                _three(ik_err),
                _three(rom),
                _three(over),
                bool(sc.get("passed")),
            )
        )
    return sorted(out, key=lambda p: (p.forearm_mm, p.upper_arm_mm))


def _three(v: list[float]) -> tuple[float, float, float]:
    return (v[0], v[1], v[2])


def plot(pts: list[Point], path: Path) -> Path:
    """Three rows (IK error, past the ROM, overstretch) x two columns (forearm, upper arm)."""
    from bench.report.plots import _figure, _save

    fig = _figure(10.0, 9.0)
    axes = fig.subplots(3, 2, sharex=True, squeeze=False)
    rows = (
        ("ik_error_deg", "IK error (deg)\nentered chain vs true joints"),
        ("beyond_rom_deg", "true joint past the\nprescribed ROM (deg)"),
        ("overstretch_deg", "true joint past its anatomical\nrange (deg; < 0: margin inside)"),
    )
    columns = (
        ("forearm_mm", "upper_arm_mm", "entered forearm error (mm), upper arm right"),
        ("upper_arm_mm", "forearm_mm", "entered upper arm error (mm), forearm right"),
    )
    for c, (x_key, other, label) in enumerate(columns):
        line = sorted((p for p in pts if getattr(p, other) == 0.0), key=lambda p: getattr(p, x_key))
        x = [getattr(p, x_key) for p in line]
        for r, (key, ylabel) in enumerate(rows):
            ax = axes[r][c]
            for j, joint in enumerate(JOINT_NAMES):
                ax.plot(x, [getattr(p, key)[j] for p in line], marker="o", label=joint)
            if key == "ik_error_deg":
                ax.axhline(3.0, color="grey", ls="--", lw=0.8, label="REQ-KIN-001 3 deg")
            if key == "overstretch_deg":
                ax.axhline(5.0, color="red", ls="--", lw=0.8, label="REQ-PAT-001 5 deg")
                ax.axhline(0.0, color="grey", lw=0.6)
            ax.grid(True, alpha=0.3)
            if c == 0:
                ax.set_ylabel(ylabel)
            if r == 0:
                ax.legend(fontsize=8)
            if r == 2:
                ax.set_xlabel(label)
            if r == 2 and c == 1:
                ax.legend(fontsize=8)
    fig.suptitle("patient_mismatch: the entered limb lengths against the true patient")
    return _save(fig, path)


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(prog="bench perf mismatch", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)  # fmt: skip
    ap.add_argument("report_dirs", type=Path, nargs="+",
                    help="report directories of patient_mismatch runs (merged)")  # fmt: skip
    ap.add_argument(
        "--out", type=Path, default=None, help=f"PNG (default REPORT_DIR/{SCENARIO}.png)"
    )
    args = ap.parse_args(argv)
    found: dict[tuple[float, float], Point] = {}
    for d in args.report_dirs:
        if not (d / "report.json").is_file():
            print(f"{d}: no report.json (bench run scenarios/{SCENARIO}.yaml --report {d})")
            return 2
        found.update({(p.forearm_mm, p.upper_arm_mm): p for p in points(d)})
    pts = [found[k] for k in sorted(found)]
    if not pts:
        print(f"{', '.join(map(str, args.report_dirs))}: no completed {SCENARIO} runs")
        return 2
    print("forearm_mm upper_arm_mm  IK error deg (sh/el/wr)  past ROM deg (sh/el/wr)  "
          "overstretch deg (sh/el/wr)  passed")  # fmt: skip
    for p in pts:
        print(f"{p.forearm_mm:+10.0f} {p.upper_arm_mm:+12.0f}  "
              + "  ".join(" ".join(f"{v:6.2f}" for v in vals) + "   "
                          for vals in (p.ik_error_deg, p.beyond_rom_deg, p.overstretch_deg))
              + ("yes" if p.passed else "NO"))  # fmt: skip
    out = plot(pts, args.out or args.report_dirs[0] / f"{SCENARIO}.png")
    print(f"plot: {out}")
    return 0

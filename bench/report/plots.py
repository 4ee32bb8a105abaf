"""PNG plots of one scenario, drawn with matplotlib's Agg canvas (no display, no pyplot state).

``plot_joints``: predicted against measured joint angles per side, the paper's Fig. 5 view;
``plot_handle_path``: the handle path in the chain plane, the paper's Fig. 3 view.
From a run record (:func:`record_plots` draws each where the record has its data):
``plot_left_right``: left against right shoulder angle, the alternating mode's anti-phase view;
``plot_bend``: the stage's bend angle against the stepper's step count (lateral bend);
``plot_forces``: each handle's force over time with the force cap (active mode).
"""

from __future__ import annotations

import io
import logging
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from bench.report.files import atomic_write_bytes
from bench.report.results import JOINT_NAMES, Timeseries

#: what makes a record worth a plot: motion of a joint, of the tail, a handle force (SI)
MOVING_RAD = np.radians(1.0)
BEND_MOVING_RAD = np.radians(0.1)

if TYPE_CHECKING:
    from matplotlib.figure import Figure

log = logging.getLogger(__name__)

DPI = 100


def _figure(width_in: float, height_in: float) -> Figure:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width_in, height_in), dpi=DPI, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def _save(fig: Figure, path: str | Path) -> Path:
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    return atomic_write_bytes(path, buf.getvalue())


def plot_joints(path: str | Path, series: Timeseries, title: str = "") -> Path:
    """One row per joint, one column per side: predicted (dashed) and measured (solid), deg."""
    sides = list(series.sides)
    if not sides:
        raise ValueError("no sides to plot")
    fig = _figure(5.0 * len(sides), 7.0)
    axes = fig.subplots(len(JOINT_NAMES), len(sides), squeeze=False, sharex=True)
    t = np.asarray(series.t_s)
    for col, side in enumerate(sides):
        s = series.sides[side]
        pred = np.degrees(s.joints_predicted_rad)
        meas = np.degrees(s.joints_measured_rad)
        for row, joint in enumerate(JOINT_NAMES):
            ax = axes[row][col]
            ax.plot(t, pred[:, row], "--", label="predicted")
            ax.plot(t, meas[:, row], "-", label="measured")
            diff = np.abs(pred[:, row] - meas[:, row])
            have = np.isfinite(diff)
            if have.any():
                panel = f"{side} {joint}: max |error| {float(diff[have].max()):.3g} deg"
            else:
                panel = f"{side} {joint}: no prediction"
            ax.set_title(panel, fontsize=9)
            ax.set_ylabel("angle (deg)")
            ax.grid(True, alpha=0.3)
            if row == len(JOINT_NAMES) - 1:
                ax.set_xlabel("time (s)")
    axes[0][0].legend(fontsize=8, loc="best")
    if title:
        fig.suptitle(title, fontsize=10)
    return _save(fig, path)


def plot_handle_path(path: str | Path, series: Timeseries, title: str = "") -> Path:
    """Handle (px, py) in the chain plane, in mm; y points to the floor, so it is drawn down."""
    fig = _figure(6.0, 5.0)
    ax = fig.subplots()
    drawn = 0
    for side, s in series.sides.items():
        for label, xy, style in (
            ("predicted", s.handle_predicted_m, "--"),
            ("measured", s.handle_measured_m, "-"),
        ):
            if xy is None or len(xy) == 0:
                continue
            mm = np.asarray(xy) * 1000.0
            ax.plot(mm[:, 0], mm[:, 1], style, label=f"{side} {label}")
            ax.plot(mm[0, 0], mm[0, 1], "o", color=ax.lines[-1].get_color(), markersize=4)
            drawn += 1
    if not drawn:
        log.debug("no handle positions to plot for %s", path)
    ax.set_xlabel("px, headward (mm)")
    ax.set_ylabel("py, towards the floor (mm)")
    ax.invert_yaxis()
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, alpha=0.3)
    if drawn:
        ax.legend(fontsize=8, loc="best")
    ax.set_title(title or "handle path", fontsize=10)
    return _save(fig, path)


def _finite(a: np.ndarray) -> np.ndarray:
    return np.isfinite(np.asarray(a, dtype=np.float64))


def _modes(record: Any) -> set[int]:
    return {int(m) for m in np.asarray(record.timeline.mode)}


def alternation(record: Any) -> float | None:
    """Correlation of left and right measured shoulder angles (-1: anti-phase), None when the
    record lacks two moving arms."""
    if not {"left", "right"} <= set(record.sides):
        return None
    a = np.asarray(record.sides["left"].q_meas_rad[:, 0], dtype=np.float64)
    b = np.asarray(record.sides["right"].q_meas_rad[:, 0], dtype=np.float64)
    ok = _finite(a) & _finite(b)
    if ok.sum() < 3 or np.ptp(a[ok]) < MOVING_RAD or np.ptp(b[ok]) < MOVING_RAD:
        return None
    return float(np.corrcoef(a[ok], b[ok])[0, 1])


def wants_left_right(record: Any) -> bool:
    """Both arms move, and the controller ran the alternating mode or the arms moved in
    anti-phase."""
    from bench.protocol import Mode

    corr = alternation(record)
    if corr is None:
        return False
    return int(Mode.PASSIVE_ALTERNATING) in _modes(record) or corr < -0.5


def wants_bend(record: Any) -> bool:
    """The tail stage moved (true or reported angle), with a step resolution to count in."""
    t = record.tail
    ok = _finite(t.true_rad) & _finite(t.reported_rad)
    if not ok.any() or not np.isfinite(record.limits.tail_steps_per_rad):
        return False
    return bool(
        np.ptp(t.true_rad[ok]) >= BEND_MOVING_RAD or np.ptp(t.reported_rad[ok]) >= BEND_MOVING_RAD
    )


def wants_forces(record: Any) -> bool:
    """The controller ran the active mode, or a handle force crossed the cap."""
    from bench.protocol import Mode

    have = any(_finite(s.handle_force_N).any() for s in record.sides.values())
    if not have:
        return False
    return int(Mode.ACTIVE) in _modes(record) or any(
        e.kind == "force_cap_exceeded" for e in record.events
    )


def plot_left_right(path: str | Path, record: Any, title: str = "") -> Path:
    """Left against right shoulder angle (measured solid, predicted dashed), and both over time:
    in phase lies on the diagonal, anti-phase on the other one."""
    t = np.asarray(record.t_s)
    left, right = record.sides["left"], record.sides["right"]
    fig = _figure(11.0, 4.5)
    ax_pp, ax_t = fig.subplots(1, 2, gridspec_kw={"width_ratios": [1, 1.6]})
    for label, ql, qr, style in (
        ("measured", left.q_meas_rad, right.q_meas_rad, "-"),
        ("predicted", np.where(left.predicted[:, None], left.q_pred_rad, np.nan),
         np.where(right.predicted[:, None], right.q_pred_rad, np.nan), "--"),
    ):  # fmt: skip
        a, b = np.degrees(ql[:, 0]), np.degrees(qr[:, 0])
        if _finite(a).any() and _finite(b).any():
            ax_pp.plot(a, b, style, label=label, linewidth=1)
    lo = np.nanmin(np.degrees(np.r_[left.q_meas_rad[:, 0], right.q_meas_rad[:, 0]]))
    hi = np.nanmax(np.degrees(np.r_[left.q_meas_rad[:, 0], right.q_meas_rad[:, 0]]))
    ax_pp.plot([lo, hi], [lo, hi], ":", color="grey", linewidth=0.8, label="in phase")
    ax_pp.set_xlabel("left shoulder (deg)")
    ax_pp.set_ylabel("right shoulder (deg)")
    ax_pp.set_aspect("equal", adjustable="datalim")
    ax_pp.grid(True, alpha=0.3)
    ax_pp.legend(fontsize=8, loc="best")
    corr = alternation(record)
    ax_pp.set_title(
        "left vs right" + (f": correlation {corr:+.2f}" if corr is not None else ""), fontsize=9
    )
    ax_t.plot(t, np.degrees(left.q_meas_rad[:, 0]), label="left shoulder")
    ax_t.plot(t, np.degrees(right.q_meas_rad[:, 0]), label="right shoulder")
    ax_t.set_xlabel("time (s)")
    ax_t.set_ylabel("angle (deg)")
    ax_t.grid(True, alpha=0.3)
    ax_t.legend(fontsize=8, loc="best")
    ax_t.set_title("shoulder angles over time", fontsize=9)
    if title:
        fig.suptitle(title, fontsize=10)
    return _save(fig, path)


def plot_bend(path: str | Path, record: Any, title: str = "") -> Path:
    """The stage's true bend angle against the stepper's count (full steps), with the line a
    stepper that loses no step stays on, and both angles (and the target) over time."""
    tail, spr = record.tail, float(record.limits.tail_steps_per_rad)
    t = np.asarray(record.t_s)
    true_deg = np.degrees(tail.true_rad)
    steps = np.asarray(tail.reported_rad) * spr
    fig = _figure(11.0, 4.5)
    ax_s, ax_t = fig.subplots(1, 2)
    ax_s.plot(steps, true_deg, "-", linewidth=1, label="stage (physics)")
    ok = _finite(steps)
    if ok.any():
        s = np.array([np.nanmin(steps), np.nanmax(steps)])
        ax_s.plot(s, np.degrees(s / spr), ":", color="grey", label="no lost steps")
    lost = np.abs(np.asarray(tail.reported_rad) - np.asarray(tail.true_rad)) * spr
    worst = float(np.nanmax(lost)) if _finite(lost).any() else float("nan")
    ax_s.set_xlabel("stepper count (full steps)")
    ax_s.set_ylabel("bend angle (deg)")
    ax_s.grid(True, alpha=0.3)
    ax_s.legend(fontsize=8, loc="best")
    ax_s.set_title(f"bend vs step count: max gap {worst:.3g} steps", fontsize=9)
    ax_t.plot(t, true_deg, "-", label="true (physics)")
    ax_t.plot(t, np.degrees(tail.reported_rad), "--", label="reported (step count)")
    if _finite(tail.target_rad).any():
        ax_t.plot(t, np.degrees(tail.target_rad), ":", label="target")
    ax_t.set_xlabel("time (s)")
    ax_t.set_ylabel("bend angle (deg)")
    ax_t.grid(True, alpha=0.3)
    ax_t.legend(fontsize=8, loc="best")
    ax_t.set_title("bend angle over time", fontsize=9)
    if title:
        fig.suptitle(title, fontsize=10)
    return _save(fig, path)


def plot_forces(path: str | Path, record: Any, title: str = "") -> Path:
    """|patient force on the grip| per side over time, the force cap and where it was crossed."""
    t = np.asarray(record.t_s)
    fig = _figure(9.0, 4.0)
    ax = fig.subplots()
    for side, s in record.sides.items():
        if _finite(s.handle_force_N).any():
            ax.plot(t, s.handle_force_N, label=f"{side} handle")
    cap = float(record.limits.force_cap_N)
    if np.isfinite(cap):
        ax.axhline(cap, color="red", linestyle="--", linewidth=1, label=f"cap {cap:g} N")
    for e in record.events:
        if e.kind == "force_cap_exceeded":
            ax.axvline(e.t_s, color="red", alpha=0.5, linewidth=1)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("force (N)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="best")
    ax.set_title(title or "handle forces", fontsize=10)
    return _save(fig, path)


def record_plots(directory: str | Path, base: str, record: Any, title: str = "") -> list[Path]:
    """Each record plot the record has the data for, as ``BASE_leftright.png``,
    ``BASE_bend.png``, ``BASE_forces.png``."""
    d = Path(directory)
    out = []
    if wants_left_right(record):
        out.append(plot_left_right(d / f"{base}_leftright.png", record, title))
    if wants_bend(record):
        out.append(plot_bend(d / f"{base}_bend.png", record, title))
    if wants_forces(record):
        out.append(plot_forces(d / f"{base}_forces.png", record, title))
    return out

"""PNG plots of one scenario, drawn with matplotlib's Agg canvas (no display, no pyplot state).

``plot_joints``: predicted against measured joint angles per side, the paper's Fig. 5 view;
``plot_handle_path``: the handle path in the chain plane, the paper's Fig. 3 view.
"""

from __future__ import annotations

import io
import logging
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from bench.report.files import atomic_write_bytes
from bench.report.results import JOINT_NAMES, Timeseries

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
                title = f"{side} {joint}: max |error| {float(diff[have].max()):.3g} deg"
            else:
                title = f"{side} {joint}: no prediction"
            ax.set_title(title, fontsize=9)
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

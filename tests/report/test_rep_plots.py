"""The plots: the joints figure's own title, and the record plots drawn where the record has
their data (alternation, lateral bend, handle forces)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

import bench.report.plots as plots
from bench.perf.video import synthetic_record


@pytest.fixture
def figures(monkeypatch: pytest.MonkeyPatch) -> list[Any]:
    """The figures the plot functions save, kept for a look at their titles."""
    saved: list[Any] = []
    real = plots._save

    def keep(fig: Any, path: str | Path) -> Path:
        saved.append(fig)
        return real(fig, path)

    monkeypatch.setattr(plots, "_save", keep)
    return saved


def _titles(fig: Any) -> list[str]:
    return [ax.get_title() for ax in fig.axes]


def test_the_joints_figure_keeps_its_own_title(tmp_path: Path, figures: list[Any]) -> None:
    series = synthetic_record(1.5).timeseries()
    plots.plot_joints(tmp_path / "j.png", series, "passive_sync[speed=0.5]")
    fig = figures[0]
    assert fig._suptitle.get_text() == "passive_sync[speed=0.5]"
    assert _titles(fig)[-1].startswith("right wrist")


def test_left_right_is_drawn_for_alternation_only(tmp_path: Path, figures: list[Any]) -> None:
    alt = synthetic_record(12.0, alternating=True)
    sync = synthetic_record(12.0)
    assert plots.alternation(alt) < -0.5 < 0.5 < plots.alternation(sync)
    assert plots.wants_left_right(alt) and not plots.wants_left_right(sync)
    assert [p.name for p in plots.record_plots(tmp_path, "alt", alt)] == ["alt_leftright.png"]
    assert plots.record_plots(tmp_path, "sync", sync) == []
    assert "correlation -" in _titles(figures[0])[0]
    still = synthetic_record(0.5)  # the arms have not moved yet
    assert plots.alternation(still) is None and not plots.wants_left_right(still)


def test_bend_plot_shows_lost_steps_against_the_count(tmp_path: Path, figures: list[Any]) -> None:
    lost = synthetic_record(2.0, bend_rad=np.radians(10.0), lost_steps=40.0)
    assert plots.wants_bend(lost)
    assert not plots.wants_bend(synthetic_record(2.0))
    out = plots.record_plots(tmp_path, "bend", lost)
    assert [p.name for p in out] == ["bend_bend.png"]
    assert out[0].stat().st_size > 10_000
    title = _titles(figures[0])[0]
    assert title.startswith("bend vs step count: max gap 40 steps"), title


def test_force_plot_is_drawn_for_the_active_mode(tmp_path: Path, figures: list[Any]) -> None:
    active = synthetic_record(2.0, active=True, force_N=35.0)
    assert plots.wants_forces(active)
    assert not plots.wants_forces(synthetic_record(2.0))
    over = synthetic_record(2.0, force_N=250.0)  # a passive run that crossed the 200 N cap
    assert plots.wants_forces(over)
    out = plots.record_plots(tmp_path, "act", active)
    assert [p.name for p in out] == ["act_forces.png"]
    ax = figures[0].axes[0]
    labels = [line.get_label() for line in ax.get_lines()]
    assert labels[:2] == ["left handle", "right handle"] and "cap 200 N" in labels
    assert np.allclose(ax.get_lines()[0].get_ydata(), 35.0)

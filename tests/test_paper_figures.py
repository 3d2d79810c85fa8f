"""offroad.paper.figures: panels take and return an ax, every figure is a valid
non-empty PNG; the deprecated offroad.figures forwards to the new homes."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from matplotlib.figure import Figure
from offroad import InvalidInputError, paper, plot
from offroad.paper import figures
from offroad.paper.measure import PaperResults

from .test_plot import png_size


@pytest.fixture(scope="module")
def results() -> PaperResults:
    return paper.measure_paper(maps=1, runs=1, sizes=(50,))


def test_write_figures_all_pngs(results: PaperResults, tmp_path: Path) -> None:
    import matplotlib.pyplot as plt

    before = len(plt.get_fignums())
    paths = figures.write_figures(results, tmp_path)
    assert len(plt.get_fignums()) == before  # standalone Figures, pyplot untouched
    assert [p.name for p in paths] == [name for name, _ in figures.FIGURES]
    for p in paths:
        w, h = png_size(p)
        assert w > 300 and h > 300 and p.stat().st_size > 10_000, p
    assert not list(tmp_path.glob(".*.tmp"))  # atomic writes leave no temp file


def test_plot_efficiency_returns_ax(results: PaperResults) -> None:
    rows = [r for r in results.rows if r["planner"] in paper.TABLE_ROWS]
    ax = Figure().add_subplot()
    assert figures.plot_efficiency(rows, ax) is ax
    assert len(ax.patches) == len(rows) == len(paper.TABLE_ROWS)  # one bar per row
    assert [round(p.get_height(), 12) for p in ax.patches] == [  # type: ignore[attr-defined]
        round(r["time_ms_mean"], 12) for r in rows
    ]


def test_efficiency_figure_leaves_out_the_ablations(
    results: PaperResults, monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    drawn: list[list[str]] = []
    real = figures.plot_efficiency

    def spy(rows, ax=None):  # type: ignore[no-untyped-def]
        drawn.append([r["planner"] for r in rows])
        return real(rows, ax)

    monkeypatch.setattr(figures, "plot_efficiency", spy)
    figures.write_figures(results, tmp_path)
    assert drawn == [list(paper.TABLE_ROWS)]


def test_planner_panels_show_each_map(results: PaperResults) -> None:
    ax = Figure().add_subplot()
    figures.plot_planner_panels(results, "optimal", [ax])
    r = results.maps[50].plans["optimal"]
    assert ax.get_title() == f"(a) 50 m × 50 m map: {r.search_nodes:,} nodes, {r.length_m:.1f} m"
    with pytest.raises(InvalidInputError, match="1 maps need 1 axes, got 2"):
        figures.plot_planner_panels(results, "optimal", [ax, Figure().add_subplot()])


def test_curvature_panels_draw_three_raw_paths_and_the_smoothed_one(
    results: PaperResults,
) -> None:
    ax = Figure().add_subplot()
    figures.plot_curvature_panels(results, [ax])
    labels = [ln.get_label() for ln in ax.get_lines()]
    for lab in ("astar-3d (raw)", "ta-astar (raw)", "ta-bvns (raw)", "ta-bvns smoothed"):
        assert lab in labels
    (smoothed,) = [ln for ln in ax.get_lines() if ln.get_label() == "ta-bvns smoothed"]
    np.testing.assert_array_equal(
        np.asarray(smoothed.get_ydata()), np.abs(results.maps[50].smoothed.curvature)
    )


def test_offroad_figures_is_a_deprecated_forward() -> None:
    from offroad import figures as old

    for name, home in (
        ("plot_route", plot),
        ("write_route_figure", plot),
        ("plot_curvature", plot),
        ("FIGURES", figures),
        ("plot_efficiency", figures),
        ("write_figures", figures),
    ):
        with pytest.warns(DeprecationWarning, match=f"use {home.__name__}.{name}"):
            assert getattr(old, name) is getattr(home, name)
    with pytest.raises(AttributeError, match="no attribute 'nope'"):
        _ = old.nope

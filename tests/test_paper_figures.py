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


def test_write_figures_all_pngs(
    results: PaperResults, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import matplotlib.pyplot as plt

    drawn: list[list[str]] = []
    real = figures.plot_efficiency

    def spy(rows, ax=None):  # type: ignore[no-untyped-def]
        drawn.append([r["planner"] for r in rows])
        return real(rows, ax)

    monkeypatch.setattr(figures, "plot_efficiency", spy)
    before = len(plt.get_fignums())
    paths = figures.write_figures(results, tmp_path)
    assert drawn == [list(paper.TABLE_ROWS)]  # Fig. 11 leaves out the ablations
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
    kappa = np.abs(results.maps[50].smoothed.curvature)
    drawn = np.asarray(smoothed.get_ydata())
    finite = np.isfinite(kappa)
    np.testing.assert_array_equal(drawn[finite], kappa[finite])
    # A kink (κ = ∞) is drawn at the top of the axes, above every finite curvature.
    assert np.all(drawn[~finite] > kappa[finite].max(initial=0.0))
    assert np.all(drawn[~finite] <= ax.get_ylim()[1])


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


def test_distribution_boxes_span_the_quartiles() -> None:
    values = {50: [10.0, 20.0, 30.0, 40.0, 100.0], 100: [1.0, 2.0, 4.0]}
    rows = [
        {"map_size_m": size, "seed": i, "planner": "ta-bvns", "search_nodes": v}
        for size, vs in values.items()
        for i, v in enumerate(vs)
    ]
    rows += [{"map_size_m": 50, "seed": 0, "planner": "not drawn", "search_nodes": 5.0}]
    ax = Figure().add_subplot()
    assert figures.plot_distributions(rows, "search_nodes", ax, rows=("ta-bvns", "optimal")) is ax
    boxes = ax.patches
    assert len(boxes) == 2  # one per size; "optimal" has no rows, "not drawn" is not asked for
    for box, vs in zip(boxes, values.values(), strict=True):
        ext = box.get_path().get_extents()  # type: ignore[attr-defined]
        q1, q3 = np.quantile(vs, [0.25, 0.75])
        assert (ext.y0, ext.y1) == pytest.approx((q1, q3))
    labels = [h.get_label() for h in ax.get_legend_handles_labels()[0]]
    assert labels == ["ta-bvns"]
    whiskers = sorted(y for ln in ax.get_lines() for y in np.asarray(ln.get_ydata(), float))
    assert whiskers[0] == 1.0 and whiskers[-1] == 100.0  # min and max, not 1.5 IQR

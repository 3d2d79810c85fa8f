"""offroad.figures: panels take and return an ax, every figure is a valid non-empty PNG."""

from __future__ import annotations

import struct

import numpy as np
import offroad
import pytest
from offroad import figures, paper

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def png_size(path) -> tuple[int, int]:
    """(width, height) from the IHDR chunk, after checking the signature."""
    data = path.read_bytes()
    assert data[:8] == PNG_SIGNATURE, path
    assert data[12:16] == b"IHDR"
    return struct.unpack(">II", data[16:24])


@pytest.fixture(scope="module")
def results():
    return paper.measure_paper(runs=1, sizes=(50,))


@pytest.fixture(scope="module")
def route():
    sc = offroad.scenarios.paper(50)
    r = offroad.plan(sc.terrain, sc.start, sc.goal, planner="ta-bvns", smooth=True)
    return sc, r


def test_write_figures_all_pngs(results, tmp_path):
    import matplotlib.pyplot as plt

    before = len(plt.get_fignums())
    paths = figures.write_figures(results, tmp_path)
    assert len(plt.get_fignums()) == before  # standalone Figures, pyplot untouched
    assert [p.name for p in paths] == [name for name, _ in figures.FIGURES]
    for p in paths:
        w, h = png_size(p)
        assert w > 300 and h > 300 and p.stat().st_size > 10_000, p
    assert not list(tmp_path.glob(".*.tmp"))  # atomic writes leave no temp file


def test_write_route_figure(route, tmp_path):
    sc, r = route
    p = figures.write_route_figure(tmp_path / "sub" / "route.png", sc.terrain, r, r.smoothed)
    w, h = png_size(p)
    assert w > 400 and h > 400


def test_plot_route_draws_on_the_given_ax(route):
    from matplotlib.figure import Figure

    sc, r = route
    fig = Figure()
    ax = fig.add_subplot()
    assert figures.plot_route(sc.terrain, r, r.smoothed, ax=ax) is ax
    labels = ax.get_legend_handles_labels()[1]
    for lab in (
        "searched cells",
        "ta-bvns grid path",
        "smoothed (bezier)",
        "filtered (key nodes)",
        "start",
        "goal",
    ):
        assert lab in labels
    # The grid path line goes through every cell centre in the plots' frame.
    (line,) = [ln for ln in ax.get_lines() if ln.get_label() == "ta-bvns grid path"]
    xy = np.column_stack(line.get_data())
    assert np.allclose(xy, sc.terrain.dem.cell_to_plot(r.cells))
    # Searched cells: an RGBA overlay with exactly the closed cells coloured.
    overlay = ax.get_images()[-1].get_array()
    assert overlay.shape == (*sc.terrain.shape, 4)
    assert int((np.asarray(overlay)[..., 3] > 0).sum()) == int(r.closed.sum())


def test_plot_route_without_closed_cells(route):
    from matplotlib.figure import Figure

    sc, _ = route
    r = offroad.plan(sc.terrain, sc.start, sc.goal, planner="ta-astar", record_closed=False)
    ax = Figure().add_subplot()
    figures.plot_route(sc.terrain, r, ax=ax)
    assert "searched cells" not in ax.get_legend_handles_labels()[1]


def test_plot_efficiency_and_curvature_return_ax(results):
    from matplotlib.figure import Figure

    ax = Figure().add_subplot()
    assert figures.plot_efficiency(results.rows, ax) is ax
    assert len(ax.patches) == len(results.rows)  # one bar per row
    assert [round(p.get_height(), 12) for p in ax.patches] == [
        round(r["time_ms_mean"], 12) for r in results.rows
    ]
    ax = Figure().add_subplot()
    s = np.array([0.0, 1.0, 2.0, 3.0])
    k = np.array([0.0, -0.3, np.inf, 0.1])
    assert figures.plot_curvature([("raw", s, k, False)], ax, limit=0.15) is ax
    limit = [ln for ln in ax.get_lines() if ln.get_label().startswith("limit")]
    assert limit and limit[0].get_ydata()[0] == 0.15
    (raw,) = [ln for ln in ax.get_lines() if ln.get_label() == "raw"]
    y = raw.get_ydata()
    assert y[1] == 0.3 and y[2] == pytest.approx(ax.get_ylim()[1] / 1.02)  # |κ|; ∞ drawn at the top

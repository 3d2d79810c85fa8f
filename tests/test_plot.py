"""offroad.plot: routes and curvature drawn in the plot frame, every PNG valid."""

from __future__ import annotations

import dataclasses
import struct
from pathlib import Path

import matplotlib
import numpy as np
import offroad
import pytest

matplotlib.use("Agg")

from matplotlib.axes import Axes
from matplotlib.figure import Figure
from offroad import Dem, PlanResult, Terrain, plan, plot
from offroad.scenarios import Scenario

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def png_size(path: Path) -> tuple[int, int]:
    """(width, height) from the IHDR chunk, after checking the signature."""
    data = path.read_bytes()
    assert data[:8] == PNG_SIGNATURE, path
    assert data[12:16] == b"IHDR"
    width, height = struct.unpack(">II", data[16:24])
    return int(width), int(height)


@pytest.fixture(scope="module")
def route() -> tuple[Scenario, PlanResult]:
    sc = offroad.scenarios.paper(50)
    r = offroad.plan(sc.terrain, sc.start, sc.goal, planner="ta-bvns", smooth=True)
    return sc, r


def test_write_route_figure(route: tuple[Scenario, PlanResult], tmp_path: Path) -> None:
    import matplotlib.pyplot as plt

    sc, r = route
    p = plot.write_route_figure(tmp_path / "sub" / "route.png", sc.terrain, r, r.smoothed)
    w, h = png_size(p)
    assert w > 400 and h > 400
    assert plt.get_fignums() == []  # a standalone Figure, pyplot untouched
    assert [q.name for q in (tmp_path / "sub").iterdir()] == ["route.png"]  # no temp file left


def test_route_title_names_the_numbers(route: tuple[Scenario, PlanResult]) -> None:
    _, r = route
    assert r.smoothed is not None
    head, smooth_line = plot.route_title(r, r.smoothed).split("\n")
    assert head == f"ta-bvns: {r.search_nodes:,} search nodes, grid path {r.length_m:.1f} m"
    assert smooth_line.startswith(f"smoothed (g2) {r.smoothed.length_m:.1f} m, ")
    assert smooth_line.endswith("feasible") == r.smoothed.feasible
    assert plot.route_title(r) == head


def test_plot_route_draws_on_the_given_ax(route: tuple[Scenario, PlanResult]) -> None:
    sc, r = route
    ax = Figure().add_subplot()
    assert plot.plot_route(sc.terrain, r, r.smoothed, ax=ax) is ax
    labels = ax.get_legend_handles_labels()[1]
    for lab in (
        "searched cells",
        "ta-bvns grid path",
        "smoothed (g2)",
        "filtered (key nodes)",
        "start",
        "goal",
    ):
        assert lab in labels
    # The grid path line goes through every cell centre in the plots' frame.
    np.testing.assert_allclose(_line(ax, "ta-bvns grid path"), sc.terrain.dem.cell_to_plot(r.cells))
    # Searched cells: an RGBA overlay with exactly the closed cells coloured.
    overlay = ax.get_images()[-1].get_array()
    assert overlay is not None and overlay.shape == (*sc.terrain.shape, 4)
    assert r.closed is not None
    assert int((np.asarray(overlay)[..., 3] > 0).sum()) == int(r.closed.sum())


def test_plot_route_without_closed_cells(route: tuple[Scenario, PlanResult]) -> None:
    sc, _ = route
    r = offroad.plan(sc.terrain, sc.start, sc.goal, planner="ta-astar", record_closed=False)
    ax = Figure().add_subplot()
    plot.plot_route(sc.terrain, r, ax=ax)
    assert "searched cells" not in ax.get_legend_handles_labels()[1]


def test_plot_curvature_draws_kinks_at_the_top() -> None:
    ax = Figure().add_subplot()
    s = np.array([0.0, 1.0, 2.0, 3.0])
    k = np.array([0.0, -0.3, np.inf, 0.1])
    assert plot.plot_curvature([("raw", s, k, False), ("smooth", s, k / 10, True)], ax) is ax
    limit = [ln for ln in ax.get_lines() if str(ln.get_label()).startswith("limit")]
    assert limit and np.asarray(limit[0].get_ydata())[0] == 0.15
    y = _line(ax, "raw")[:, 1]
    top = 1.0 * 1.1  # no finite |κ| above 1: the axes top at 1.1 (+2 %)
    assert y[1] == 0.3 and y[2] == pytest.approx(top) == pytest.approx(ax.get_ylim()[1] / 1.02)
    (kink,) = _line(ax, "raw: κ = ∞")
    assert kink.tolist() == [2.0, pytest.approx(top)]
    (smooth,) = [ln for ln in ax.get_lines() if ln.get_label() == "smooth"]
    assert smooth.get_linestyle() == "-" and smooth.get_color() == "#1f3cff"


def _line(ax: Axes, label: str) -> np.ndarray:
    (line,) = [ln for ln in ax.get_lines() if ln.get_label() == label]
    return np.column_stack(line.get_data())


def test_route_on_a_geographic_dem_is_drawn_in_lon_lat() -> None:
    """On an EPSG:4326 DEM the axes are longitude and latitude: the grid path (cells)
    and the smoothed route (CRS degrees) land on the same degrees, which are what a
    user reads off the figure and types back as --start-xy; the map is true to scale."""
    rng = np.random.default_rng(3)
    dem = Dem(
        rng.normal(0.0, 0.05, (30, 40)),
        cell_size_m=(9.3, 11.1),
        origin=(-97.5, 33.2),
        crs="EPSG:4326",
        crs_cell_size=1e-4,
    )
    with pytest.warns(offroad.FitWarning, match="rho_und_m"):  # 8 m < the 9.3 m cells
        t = Terrain(dem)
    r = plan(t, (3, 3), (26, 36), smooth=True)
    assert r.smoothed is not None
    ax = Figure().add_subplot()
    assert plot.plot_route(t, r, r.smoothed, ax) is ax
    grid = _line(ax, f"{r.planner} grid path")  # the default planner's
    smoothed = _line(ax, "smoothed (g2)")
    # The grid path goes through the cell centres: x0 + (c + 0.5)·sx, y0 − (r + 0.5)·sy.
    np.testing.assert_allclose(grid[0], [-97.5 + 3.5e-4, 33.2 - 3.5e-4], rtol=0, atol=1e-12)
    np.testing.assert_allclose(grid[-1], [-97.5 + 36.5e-4, 33.2 - 26.5e-4], rtol=0, atol=1e-12)
    # The smoothed route starts and ends on the same centres and spans the same extent.
    np.testing.assert_allclose(smoothed[[0, -1]], grid[[0, -1]], rtol=0, atol=1e-9)
    np.testing.assert_allclose(
        [smoothed.min(axis=0), smoothed.max(axis=0)],
        [grid.min(axis=0), grid.max(axis=0)],
        rtol=0,
        atol=1e-9,
    )
    left, right, bottom, top = dem.plot_extent
    assert (left, right, bottom, top) == pytest.approx((-97.5, -97.496, 33.197, 33.2), abs=1e-12)
    assert ax.get_xlim() == pytest.approx((left, right), abs=1e-12)
    assert ax.get_ylim() == pytest.approx((bottom, top), abs=1e-12)
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("longitude (°)", "latitude (°)")
    # True to scale: one degree up is 11.1e4 m, one across 9.3e4 m.
    assert ax.get_aspect() == pytest.approx(11.1 / 9.3)


def test_route_plot_marks_violations_and_lists_the_terrain_classes() -> None:
    """An infeasible route's failing samples are crosses at their CRS position; the
    legend lists the surface classes present, nodata and water."""
    z = np.zeros((40, 40))
    z[:3, 30:] = np.nan
    surface = np.full((40, 40), 4, dtype=np.uint8)
    surface[20:24, 5:9] = 6
    surface[30:, :10] = 5
    t = Terrain(Dem(z, origin=(1000.0, 2000.0), crs="EPSG:32614"), surface=surface)
    r = plan(t, (5, 5), (35, 35), "optimal", smooth=True, vehicle=offroad.Vehicle(width_m=1.0))
    assert r.smoothed is not None
    hard = dataclasses.replace(
        r.smoothed,
        feasible=False,
        violations=[offroad.Violation(3, "curvature", 1.0, 0.15)],
    )
    ax = Figure().add_subplot()
    plot.plot_route(t, r, hard, ax)
    (cross,) = _line(ax, "violations (curvature)")
    np.testing.assert_allclose(cross, hard.xy[3], rtol=0, atol=1e-12)
    labels = [tx.get_text() for tx in ax.get_legend().get_texts()]
    for name in ("dirt", "sand", "water", "nodata", "start", "goal"):
        assert name in labels, labels
    assert ax.get_xlabel() == "x (EPSG:32614)"
    # Without a violation there is no cross.
    ax2 = Figure().add_subplot()
    plot.plot_route(t, r, dataclasses.replace(r.smoothed, violations=[]), ax2)
    assert not [ln for ln in ax2.get_lines() if ln.get_label().startswith("violations")]

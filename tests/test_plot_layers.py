"""Layer plots: every function takes and returns an axes; figures are valid PNGs."""

from __future__ import annotations

from pathlib import Path

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")

from matplotlib.colors import LogNorm, to_rgb
from matplotlib.figure import Figure
from offroad import InvalidInputError, Terrain, figures
from offroad import plot as P
from offroad.scenarios import paper

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def terrain() -> Terrain:
    return paper(50, seed=0).terrain


def _axes() -> object:
    return Figure().add_subplot()


def test_map_colours_follow_the_paper(terrain: Terrain) -> None:
    rgb = P.map_rgb(terrain)
    assert rgb.shape == (*terrain.shape, 3)
    assert rgb.min() >= 0.0 and rgb.max() <= 1.0
    s = terrain.surface
    # Water and trees are drawn flat in their own colours.
    np.testing.assert_allclose(
        rgb[s == 6], np.broadcast_to(to_rgb(P.SURFACE_COLOURS[6]), rgb[s == 6].shape)
    )
    np.testing.assert_allclose(
        rgb[s == 7], np.broadcast_to(to_rgb(P.SURFACE_COLOURS[7]), rgb[s == 7].shape)
    )
    # Sand is yellow (red and green above blue), dirt green (green dominant).
    sand = rgb[(s == 5) & ~terrain.impassable].mean(axis=0)
    dirt = rgb[(s == 4) & ~terrain.impassable].mean(axis=0)
    assert sand[0] > sand[2] and sand[1] > sand[2]
    assert dirt[1] > dirt[0] and dirt[1] > dirt[2]
    # Too-steep land is darker than the average land of its class.
    steep = (terrain.slope_percent > 40) & ~np.isin(s, (6, 7))
    assert rgb[steep].sum(axis=1).mean() < rgb[~steep & ~np.isin(s, (6, 7))].sum(axis=1).mean()


def test_plot_map_returns_the_given_axes_with_a_legend(terrain: Terrain) -> None:
    ax = _axes()
    assert P.plot_map(terrain, ax, start=(5, 5), goal=(45, 45)) is ax
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    for name in ("dirt", "sand", "compacted_gravel", "water", "obstacle", "too steep", "start"):
        assert name in labels
    assert ax.get_xlim() == (0.0, 50.0) and ax.get_ylim() == (0.0, 50.0)


@pytest.mark.parametrize("name", ["slope_percent", "roughness", "sigma", "potential", "impassable"])
def test_plot_layer_has_colourbar_and_units(terrain: Terrain, name: str) -> None:
    ax = _axes()
    assert P.plot_layer(terrain, name, ax) is ax
    image = ax.get_images()[0]
    assert len(ax.figure.axes) == 2  # the colourbar's axes
    if name == "potential":
        assert isinstance(image.norm, LogNorm)
        assert image.norm.vmax == pytest.approx(float(terrain.potential.max()))
    if name == "slope_percent":
        assert "(%)" in ax.get_title()


def test_plot_layer_rejects_unknown_names(terrain: Terrain) -> None:
    with pytest.raises(InvalidInputError, match="cannot plot layer 'nope'"):
        P.plot_layer(terrain, "nope", _axes())


def test_plot_surface_3d_needs_3d_axes(terrain: Terrain) -> None:
    ax3 = Figure().add_subplot(projection="3d")
    assert P.plot_surface_3d(terrain, ax3) is ax3
    with pytest.raises(InvalidInputError, match="3-D axes"):
        P.plot_surface_3d(terrain, _axes())


def test_ax_none_makes_a_pyplot_figure(terrain: Terrain) -> None:
    import matplotlib.pyplot as plt

    ax = P.plot_layer(terrain, "sigma")
    try:
        assert ax.figure in [plt.figure(n) for n in plt.get_fignums()]
    finally:
        plt.close("all")


def test_write_layer_figures_writes_valid_pngs(terrain: Terrain, tmp_path: Path) -> None:
    import matplotlib.pyplot as plt

    out = tmp_path / "figs"
    paths = P.write_layer_figures(terrain, out)
    names = ["map.png", "slope.png", "roughness.png", "potential.png", "surface3d.png"]
    assert [p.name for p in paths] == names
    assert sorted(p.name for p in out.iterdir()) == sorted(names)  # no temp files left
    for p in paths:
        data = p.read_bytes()
        assert data[:8] == PNG_MAGIC and len(data) > 10_000
        img = matplotlib.image.imread(p)
        assert img.shape[0] > 300 and img.shape[1] > 300
        assert img[..., :3].std() > 0.05  # not a blank canvas
    assert plt.get_fignums() == []  # no pyplot figures left open


def _line(ax: object, label: str) -> np.ndarray:
    (line,) = [ln for ln in ax.get_lines() if ln.get_label() == label]  # type: ignore[attr-defined]
    return np.column_stack(line.get_data())


def test_route_on_a_geographic_dem_is_drawn_in_metres() -> None:
    """On an EPSG:4326 DEM the smoothed route (CRS degrees) and the grid path (cells)
    land on the same metres of the map: the route is not collapsed into a corner."""
    from offroad import Dem, plan

    rng = np.random.default_rng(3)
    dem = Dem(
        rng.normal(0.0, 0.05, (30, 40)),
        cell_size_m=(9.3, 11.1),
        origin=(-97.5, 33.2),
        crs="EPSG:4326",
        crs_cell_size=1e-4,
    )
    t = Terrain(dem)
    r = plan(t, (3, 3), (26, 36), smooth=True)
    assert r.smoothed is not None
    ax = _axes()
    assert figures.plot_route(t, r, r.smoothed, ax) is ax
    grid = _line(ax, "ta-bvns grid path")
    smoothed = _line(ax, "smoothed (bezier)")
    # The grid path goes through the cell centres: (c + 0.5)·9.3 m, (30 − r − 0.5)·11.1 m.
    np.testing.assert_allclose(grid[0], [3.5 * 9.3, 26.5 * 11.1], rtol=0, atol=1e-9)
    np.testing.assert_allclose(grid[-1], [36.5 * 9.3, 3.5 * 11.1], rtol=0, atol=1e-9)
    # The smoothed route starts and ends on the same centres and spans the same extent.
    np.testing.assert_allclose(smoothed[[0, -1]], grid[[0, -1]], rtol=0, atol=1e-6)
    np.testing.assert_allclose(
        [smoothed.min(axis=0), smoothed.max(axis=0)],
        [grid.min(axis=0), grid.max(axis=0)],
        rtol=0,
        atol=1e-6,
    )
    left, right, bottom, top = dem.plot_extent
    assert (left, bottom) == (0.0, 0.0) and ax.get_xlim() == pytest.approx((0.0, right))
    assert right == pytest.approx(40 * 9.3) and top == pytest.approx(30 * 11.1)

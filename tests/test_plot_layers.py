"""offroad.plot_layers: every function takes and returns an axes; figures are valid PNGs."""

from __future__ import annotations

from pathlib import Path

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")

from matplotlib.colors import LogNorm, to_rgb
from matplotlib.figure import Figure
from offroad import InvalidInputError, Terrain
from offroad import plot_layers as P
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
    # No CRS: the axes are columns and rows (row 0 at the top), cell centres on integers.
    assert ax.get_xlim() == (-0.5, 49.5) and ax.get_ylim() == (49.5, -0.5)
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("column", "row")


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


def test_offroad_plot_re_exports_the_layer_maps() -> None:
    from offroad import plot

    for name in P.__all__:
        assert getattr(plot, name) is getattr(P, name), name


def test_surface_3d_draws_no_curtains_at_nodata() -> None:
    """Faces with a nodata corner are transparent: nothing is drawn down to a made-up
    floor along a nodata edge; every other face keeps its map colour."""
    from offroad import Dem

    z = np.tile(np.linspace(10.0, 20.0, 12), (10, 1))
    z[3:6, 4:8] = np.nan
    t = Terrain(Dem(z, origin=(100.0, 200.0), crs="EPSG:32614"))
    ax = Figure().add_subplot(projection="3d")
    P.plot_surface_3d(t, ax)
    (surface,) = ax.collections
    # get_facecolor() is in drawing (depth) order; the 3-D colours and corners of the
    # faces are in the order plot_surface made them.
    alpha = surface._facecolor3d[:, 3]
    faces = surface._faces  # (n, 4, 3) corners of each face
    nan_xy = {tuple(np.round(p, 6)) for p in t.dem.cell_to_plot(np.argwhere(np.isnan(z)))}
    has_nan = np.array([any(tuple(np.round(v[:2], 6)) in nan_xy for v in f) for f in faces])
    assert len(faces) == len(alpha) == 9 * 11
    np.testing.assert_array_equal(alpha == 0.0, has_nan)
    assert has_nan.sum() == 4 * 5 and (alpha[~has_nan] == 1.0).all()
    # The opaque faces stay on the real surface: no corner at a made-up floor.
    assert faces[~has_nan][:, :, 2].min() >= 10.0 - 1e-9
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("x (EPSG:32614)", "y (EPSG:32614)")


def test_map_legend_lists_nodata_and_water_below_the_level() -> None:
    from offroad import CostParams, Dem

    z = np.tile(np.linspace(-1.0, 1.0, 12), (12, 1))
    z[0, 0] = np.nan
    t = Terrain(Dem(z), params=CostParams(water_level_m=0.0))
    ax = P.plot_map(t, _axes())
    labels = [tx.get_text() for tx in ax.get_legend().get_texts()]
    assert labels[:3] == ["firm_dirt", "water", "nodata"]
    rgb = P.map_rgb(t)
    np.testing.assert_allclose(rgb[5, 2], to_rgb(P.SURFACE_COLOURS[6]))  # below 0 m: water
    np.testing.assert_allclose(rgb[0, 0], to_rgb(P.NODATA_COLOUR))

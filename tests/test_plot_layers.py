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

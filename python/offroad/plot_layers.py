"""Figures of the terrain layers, drawn as the paper draws its maps (Fig. 5-8).

matplotlib is imported inside the functions only, so that ``import offroad``
stays light. Every plotting function takes an optional ``ax`` and returns the
axes it drew on; with ``ax=None`` it makes a new figure through pyplot (for
interactive use). :func:`write_layer_figures` never touches pyplot: it draws on
standalone ``Figure`` objects rendered by Agg and writes each PNG atomically.
Routes and curves drawn over these maps are in :mod:`offroad.plot`.

Axes are the plot frame of :mod:`offroad.dem`: the DEM's CRS coordinates
(longitude and latitude on a geographic DEM), or columns and rows when it has no
CRS, so a point read off a figure can be typed back as ``--start-xy`` or
``--start row,col``; the map is drawn true to scale (:attr:`Dem.plot_aspect
<offroad.dem.Dem.plot_aspect>`). :meth:`Dem.cell_to_plot
<offroad.dem.Dem.cell_to_plot>` and :meth:`Dem.xy_to_plot
<offroad.dem.Dem.xy_to_plot>` map cells and CRS points into it.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from offroad._figure import new_axes, new_figure, save_png
from offroad.config import OBSTACLE_CODE, WATER_CODE
from offroad.errors import InvalidInputError

if TYPE_CHECKING:
    from matplotlib.axes import Axes

    from offroad.terrain import Terrain

__all__ = [
    "NODATA_COLOUR",
    "SURFACE_COLOURS",
    "legend_handles",
    "map_legend",
    "map_rgb",
    "plot_layer",
    "plot_map",
    "plot_surface_3d",
    "write_layer_figures",
]

#: Map colour of each surface code: dirt green, gravel grey, sand yellow (Sec. 7.1),
#: water blue, trees dark green.
SURFACE_COLOURS: dict[int, str] = {
    0: "#c9c9c4",  # smooth gravel
    1: "#a9a9a3",  # compacted gravel
    2: "#8c8c86",  # washboard gravel
    3: "#9dc46a",  # firm dirt
    4: "#6fa84a",  # dirt
    5: "#ecd67a",  # sand
    WATER_CODE: "#3a78c9",
    OBSTACLE_CODE: "#1f4a1c",
}
_UNKNOWN_COLOUR = "#d98cd9"
#: Colour of nodata cells (no elevation) on the maps.
NODATA_COLOUR = "#ffffff"
#: Size in inches of a figure made for ``ax=None``.
_FIGSIZE = (7.0, 6.0)

#: Label, unit and colour map of each layer :func:`plot_layer` draws.
_LAYER_STYLE: dict[str, tuple[str, str, str]] = {
    "elevation": ("Elevation", "m", "terrain"),
    "slope_percent": ("Slope", "%", "magma_r"),
    "theta": ("Slope angle θ", "rad", "magma_r"),
    "rolling_resistance": ("Rolling resistance f_r", "-", "YlOrBr"),
    "surface_cost": ("Surface cost C·f_r", "-", "YlOrBr"),
    "slope_penalty": ("Slope penalty k0", "per m climbed", "YlOrBr"),
    "sigma": ("3×3 elevation σ", "m", "viridis"),
    "roughness": ("Roughness (plane residual σ)", "m", "viridis"),
    "potential": ("Repulsive potential P (log scale)", "-", "inferno"),
    "impassable": ("Impassable", "bool", "Greys"),
    "undulating": ("Undulating", "bool", "Greys"),
}


def _centre_axes(terrain: Terrain, step: int) -> tuple[np.ndarray, np.ndarray]:
    """Plot-frame ``x`` of every ``step``-th column centre and ``y`` of every
    ``step``-th row centre (a contour or surface grid)."""
    rows, cols = terrain.shape
    cs = np.arange(0, cols, step)
    rs = np.arange(0, rows, step)
    x = terrain.dem.cell_to_plot(np.column_stack([np.zeros_like(cs), cs]))[:, 0]
    y = terrain.dem.cell_to_plot(np.column_stack([rs, np.zeros_like(rs)]))[:, 1]
    return x, y


def _fill_nodata(z: np.ndarray) -> np.ndarray:
    """``z`` with each NaN replaced by the nearest value on its row (else column), so
    that the hillshade draws no cliff along a nodata edge."""
    out = z.copy()
    for a in (out, out.T):  # rows first, then the columns of what is left
        missing = np.isnan(a)
        if not missing.any():
            break
        n = a.shape[1]
        idx = np.where(~missing, np.arange(n), -1)
        fwd = np.maximum.accumulate(idx, axis=1)
        bwd = np.where(~missing, np.arange(n), n)
        bwd = np.minimum.accumulate(bwd[:, ::-1], axis=1)[:, ::-1]
        col = np.arange(n)
        use_fwd = (fwd >= 0) & ((bwd >= n) | (col - fwd <= bwd - col))
        pick = np.where(use_fwd, fwd, bwd)
        ok = missing & (pick >= 0) & (pick < n)
        rows = np.nonzero(ok)[0]
        a[ok] = a[rows, pick[ok]]
    out[np.isnan(out)] = np.nanmin(z) if not np.isnan(z).all() else 0.0
    return out


def _hillshade(terrain: Terrain) -> np.ndarray:
    from matplotlib.colors import LightSource

    z = _fill_nodata(np.array(terrain.elevation, dtype=np.float64))
    dx, dy = terrain.cell_size_m
    return LightSource(azdeg=315, altdeg=45).hillshade(z, vert_exag=2.0, dx=dx, dy=dy)


def _too_steep(terrain: Terrain) -> np.ndarray:
    return terrain.slope_percent > terrain.params.max_gradeability_percent


def _water(terrain: Terrain) -> np.ndarray:
    """Water cells: surface code 6, or below ``water_level_m`` when it is set."""
    water = np.asarray(terrain.surface) == WATER_CODE
    level = terrain.params.water_level_m
    if level is not None:
        with np.errstate(invalid="ignore"):
            water = water | (np.asarray(terrain.elevation) < level)
    return water


def _obstacles(terrain: Terrain) -> np.ndarray:
    """Obstacle cells: surface code 7, or blocked by an obstacle mask (``--obstacles``,
    vector obstacles), i.e. impassable for no other reason."""
    surface = np.asarray(terrain.surface)
    other = _water(terrain) | _too_steep(terrain) | np.isnan(terrain.elevation)
    return (surface == OBSTACLE_CODE) | (np.asarray(terrain.impassable) & ~other)


def _style_axes(terrain: Terrain, ax: Axes) -> None:
    """Labels the axes in the plot frame (CRS or cells) and draws the map to scale."""
    xlabel, ylabel = terrain.dem.plot_labels
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.ticklabel_format(useOffset=False, style="plain")  # coordinates as typed, no offset
    from matplotlib.ticker import MaxNLocator

    # At most 5 intervals: six-digit eastings (UTM) on a tall map's narrow axis overlapped.
    ax.xaxis.set_major_locator(MaxNLocator(nbins=5))
    ax.set_aspect(terrain.dem.plot_aspect)


def _hatched(terrain: Terrain) -> list[tuple[np.ndarray, str, str]]:
    """The masks drawn hatched on the map: (mask, hatch pattern, legend label)."""
    return [
        (_too_steep(terrain), "////", "too steep"),
        (np.asarray(terrain.undulating), "....", "undulating"),
    ]


def map_rgb(terrain: Terrain) -> np.ndarray:
    """The map image, ``(rows, cols, 3)`` floats in 0…1: surface colours shaded by
    the hillshade, water and trees flat, too-steep cells darkened."""
    from matplotlib.colors import to_rgb

    surface = terrain.surface
    rgb = np.empty((*terrain.shape, 3))
    rgb[:] = to_rgb(_UNKNOWN_COLOUR)
    for code, colour in SURFACE_COLOURS.items():
        rgb[surface == code] = to_rgb(colour)
    water = _water(terrain)
    rgb[water] = to_rgb(SURFACE_COLOURS[WATER_CODE])
    obstacles = _obstacles(terrain)
    rgb[obstacles] = to_rgb(SURFACE_COLOURS[OBSTACLE_CODE])
    shade = _hillshade(terrain)[..., None]
    flat = water | obstacles | np.isnan(terrain.elevation)
    rgb = np.where(flat[..., None], rgb, rgb * (0.45 + 0.65 * shade))
    rgb[_too_steep(terrain) & ~flat] *= 0.45
    rgb[np.isnan(terrain.elevation)] = to_rgb(NODATA_COLOUR)
    return np.clip(rgb, 0.0, 1.0)


def plot_map(
    terrain: Terrain,
    ax: Axes | None = None,
    *,
    start: tuple[int, int] | None = None,
    goal: tuple[int, int] | None = None,
    legend: bool = True,
) -> Axes:
    """The 2-D map as in the paper: hillshaded elevation blended with surface colours
    (dirt green, gravel grey, sand yellow), water blue, trees dark green, too-steep
    cells dark and hatched, undulating cells dotted; optional start/goal markers."""

    ax = new_axes(ax, _FIGSIZE)
    extent = terrain.dem.plot_extent
    ax.imshow(
        map_rgb(terrain),
        extent=extent,
        origin="upper",
        interpolation="nearest",
        aspect=terrain.dem.plot_aspect,
    )
    xs, ys = _centre_axes(terrain, 1)
    hatched = _hatched(terrain)
    for mask, hatch, _ in hatched:
        if mask.any():
            ax.contourf(
                xs, ys, mask.astype(float), levels=[0.5, 1.5], colors="none", hatches=[hatch]
            )
    for cell, marker, label in ((start, "o", "start"), (goal, "*", "goal")):
        if cell is not None:
            x, y = terrain.dem.cell_to_plot(cell)
            ax.plot(x, y, marker, color="red", markersize=11, markeredgecolor="k", label=label)
    ax.set_xlim(extent[0], extent[1])
    ax.set_ylim(extent[2], extent[3])
    _style_axes(terrain, ax)
    if legend:
        map_legend(terrain, ax)
    return ax


def legend_handles(terrain: Terrain) -> list[Any]:
    """The legend entries of the map: each surface class present (water counted
    where it is drawn, below the water level included), nodata, and the hatched
    too-steep and undulating cells."""
    from matplotlib.patches import Patch

    names = terrain.params.surface_names()
    nodata = np.isnan(terrain.elevation)
    water = _water(terrain) & ~nodata
    obstacles = _obstacles(terrain) & ~nodata & ~water
    codes = {int(c) for c in np.unique(np.asarray(terrain.surface)[~nodata & ~water & ~obstacles])}
    if water.any():
        codes.add(WATER_CODE)
    if obstacles.any():
        codes.add(OBSTACLE_CODE)
    handles: list[Any] = [
        Patch(
            facecolor=SURFACE_COLOURS.get(c, _UNKNOWN_COLOUR),
            edgecolor="0.6",
            label=names.get(c, f"code {c}"),
        )
        for c in sorted(codes)
    ]
    if nodata.any():
        handles.append(Patch(facecolor=NODATA_COLOUR, edgecolor="0.3", label="nodata"))
    handles += [
        Patch(facecolor="white", edgecolor="k", hatch=h, label=lab)
        for mask, h, lab in _hatched(terrain)
        if mask.any()
    ]
    return handles


def map_legend(terrain: Terrain, ax: Axes) -> None:
    """The map's legend (:func:`legend_handles`) and whatever ``ax`` has labelled,
    outside the axes on the right."""
    handles = legend_handles(terrain) + ax.get_legend_handles_labels()[0]
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)


def plot_layer(terrain: Terrain, name: str, ax: Axes | None = None) -> Axes:
    """One layer as an image with a colourbar and units; the potential on a log scale
    (it spans 0 … about 5·10⁵, D6). ``name`` is one of the keys of the style table:
    elevation, slope_percent, theta, rolling_resistance, surface_cost,
    slope_penalty, sigma, roughness, potential, impassable, undulating."""
    from matplotlib.colors import LogNorm

    if name not in _LAYER_STYLE:
        raise InvalidInputError(
            f"cannot plot layer '{name}'; choose one of: {', '.join(_LAYER_STYLE)}"
        )
    title, unit, cmap = _LAYER_STYLE[name]
    data = np.asarray(terrain.layer(name), dtype=np.float64)
    norm = None
    if name == "potential":
        positive = data[data > 0]
        vmax = float(positive.max()) if positive.size else 1.0
        vmin = max(float(positive.min()) if positive.size else 1.0, vmax * 1e-9)
        norm = LogNorm(vmin=vmin, vmax=vmax, clip=True)
        data = np.where(data > 0, data, vmin)
    ax = new_axes(ax, _FIGSIZE)
    img = ax.imshow(
        data,
        extent=terrain.dem.plot_extent,
        origin="upper",
        cmap=cmap,
        norm=norm,
        interpolation="nearest",
        aspect=terrain.dem.plot_aspect,
    )
    bar = ax.figure.colorbar(img, ax=ax, shrink=0.85)
    label = title if unit in ("bool", "-") else f"{title} ({unit})"
    bar.set_label(label)
    ax.set_title(label)
    _style_axes(terrain, ax)
    return ax


def plot_surface_3d(terrain: Terrain, ax: Axes | None = None, *, max_cells: int = 120) -> Axes:
    """The DEM as a 3-D surface coloured like :func:`plot_map` (the paper's 3-D maps).

    ``ax`` must be a 3-D axes (``projection="3d"``); grids larger than
    ``max_cells`` per side are subsampled for drawing speed.
    """
    got = new_axes(ax, _FIGSIZE, projection="3d")
    if not hasattr(got, "plot_surface"):
        raise InvalidInputError("plot_surface_3d needs a 3-D axes (projection='3d')")
    ax3: Any = got  # an Axes3D; mpl_toolkits ships no type information
    rows, cols = terrain.shape
    step = max(1, int(np.ceil(max(rows, cols) / max_cells)))
    x, y = _centre_axes(terrain, step)
    xx, yy = np.meshgrid(x, y)
    z = np.array(terrain.elevation[::step, ::step], dtype=np.float64)
    colours = np.ones((*z.shape, 4))
    colours[..., :3] = map_rgb(terrain)[::step, ::step]
    # A face is drawn only when its four corners have an elevation: the faces at a
    # nodata edge are transparent, so no curtain drops to a made-up floor there.
    missing = np.isnan(z)
    touches = missing.copy()
    touches[:-1, :] |= missing[1:, :]
    touches[:, :-1] |= missing[:, 1:]
    touches[:-1, :-1] |= missing[1:, 1:]
    colours[touches, 3] = 0.0
    z[missing] = np.nanmin(z) if not missing.all() else 0.0
    ax3.plot_surface(xx, yy, z, facecolors=colours, rstride=1, cstride=1, linewidth=0, shade=False)
    xlabel, ylabel = terrain.dem.plot_labels
    ax3.set_xlabel(xlabel)
    ax3.set_ylabel(ylabel)
    if terrain.dem.crs is None:
        ax3.set_ylim(y.max(), y.min())  # rows grow downwards, as on the 2-D maps
    ax3.set_zlabel("elevation (m)")
    ax3.view_init(elev=45, azim=-60)
    return got


def write_layer_figures(terrain: Terrain, out_dir: str | os.PathLike[str]) -> list[Path]:
    """Writes ``map.png``, ``slope.png``, ``roughness.png``, ``potential.png`` and
    ``surface3d.png`` into ``out_dir`` (created if needed); returns their paths."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    jobs: list[tuple[str, Callable[[Axes], Axes]]] = [
        ("map.png", lambda ax: plot_map(terrain, ax)),
        ("slope.png", lambda ax: plot_layer(terrain, "slope_percent", ax)),
        ("roughness.png", lambda ax: plot_layer(terrain, "roughness", ax)),
        ("potential.png", lambda ax: plot_layer(terrain, "potential", ax)),
    ]
    for name, draw in jobs:
        fig = new_figure((7.5, 6))
        draw(fig.add_subplot())
        paths.append(save_png(fig, out / name))
    fig = new_figure((8, 6.5))
    plot_surface_3d(terrain, fig.add_subplot(projection="3d"))
    paths.append(save_png(fig, out / "surface3d.png"))
    return paths

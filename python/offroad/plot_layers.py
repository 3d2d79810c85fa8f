"""Figures of the terrain layers, drawn as the paper draws its maps (Fig. 5-8).

matplotlib is imported inside the functions only, so that ``import offroad``
stays light. Every plotting function takes an optional ``ax`` and returns the
axes it drew on; with ``ax=None`` it makes a new figure through pyplot (for
interactive use). :func:`write_layer_figures` never touches pyplot: it draws on
standalone ``Figure`` objects rendered by Agg and writes each PNG atomically.
Routes and curves drawn over these maps are in :mod:`offroad.plot`.

Axes are the plot frame of :mod:`offroad.dem`: metres from the map's west and
south edges (``x`` east, ``y`` north), so a 50 m map spans 0…50 m;
:meth:`Dem.cell_to_plot <offroad.dem.Dem.cell_to_plot>` and
:meth:`Dem.xy_to_plot <offroad.dem.Dem.xy_to_plot>` map cells and CRS points
into it.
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
    "SURFACE_COLOURS",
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


def _hillshade(terrain: Terrain) -> np.ndarray:
    from matplotlib.colors import LightSource

    z = np.array(terrain.elevation, dtype=np.float64)
    z[np.isnan(z)] = np.nanmin(z)
    dx, dy = terrain.cell_size_m
    return LightSource(azdeg=315, altdeg=45).hillshade(z, vert_exag=2.0, dx=dx, dy=dy)


def _too_steep(terrain: Terrain) -> np.ndarray:
    return terrain.slope_percent > terrain.params.max_gradeability_percent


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
    shade = _hillshade(terrain)[..., None]
    flat = np.isin(surface, (WATER_CODE, OBSTACLE_CODE)) | np.isnan(terrain.elevation)
    rgb = np.where(flat[..., None], rgb, rgb * (0.45 + 0.65 * shade))
    rgb[_too_steep(terrain) & ~flat] *= 0.45
    rgb[np.isnan(terrain.elevation)] = 1.0  # nodata: white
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
    ax.imshow(map_rgb(terrain), extent=extent, origin="upper", interpolation="nearest")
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
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_aspect("equal")
    if legend:
        _map_legend(terrain, ax)
    return ax


def _map_legend(terrain: Terrain, ax: Axes) -> None:
    from matplotlib.patches import Patch

    names = terrain.params.surface_names()
    handles: list[Any] = [
        Patch(
            facecolor=SURFACE_COLOURS.get(int(c), _UNKNOWN_COLOUR),
            label=names.get(int(c), f"code {c}"),
        )
        for c in np.unique(terrain.surface)
    ]
    hatched = _hatched(terrain)
    handles += [
        Patch(facecolor="white", edgecolor="k", hatch=h, label=lab)
        for mask, h, lab in hatched
        if mask.any()
    ]
    handles += ax.get_legend_handles_labels()[0]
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
    )
    bar = ax.figure.colorbar(img, ax=ax, shrink=0.85)
    label = title if unit in ("bool", "-") else f"{title} ({unit})"
    bar.set_label(label)
    ax.set_title(label)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_aspect("equal")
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
    z[np.isnan(z)] = np.nanmin(z)
    colours = map_rgb(terrain)[::step, ::step]
    ax3.plot_surface(xx, yy, z, facecolors=colours, rstride=1, cstride=1, linewidth=0, shade=False)
    ax3.set_xlabel("x (m)")
    ax3.set_ylabel("y (m)")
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

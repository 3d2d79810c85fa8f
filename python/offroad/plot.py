"""Route and curve figures, drawn over the layer maps of :mod:`offroad.plot_layers`.

matplotlib is imported inside the functions only, so that ``import offroad``
stays light. Functions that draw one panel take an ``ax`` and return it (with
``ax=None`` they make a pyplot figure, for interactive use);
:func:`write_route_figure` draws on a standalone ``Figure`` rendered by Agg
(pyplot untouched) and writes the PNG atomically.

Axes are the plot frame of :mod:`offroad.dem`: the DEM's CRS coordinates, or
columns and rows when it has no CRS, so a point read off a route figure can be
typed back as a start, goal or via point. Grid paths are placed with
:meth:`Dem.cell_to_plot <offroad.dem.Dem.cell_to_plot>`, smoothed paths (CRS
coordinates) with :meth:`Dem.xy_to_plot <offroad.dem.Dem.xy_to_plot>`.

The layer maps are re-exported here, so ``offroad.plot.plot_map`` and
``offroad.plot.write_layer_figures`` keep working.
"""

from __future__ import annotations

import itertools
import os
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

from offroad._figure import new_axes, new_figure, save_png
from offroad.plot_layers import (
    NODATA_COLOUR,
    SURFACE_COLOURS,
    legend_handles,
    map_legend,
    map_rgb,
    plot_layer,
    plot_map,
    plot_surface_3d,
    write_layer_figures,
)

if TYPE_CHECKING:
    from matplotlib.axes import Axes

    from offroad.planning import PlanResult
    from offroad.smoothing import SmoothedPath
    from offroad.terrain import Terrain

__all__ = [
    "NODATA_COLOUR",
    "SURFACE_COLOURS",
    "CurvatureSeries",
    "legend_handles",
    "map_legend",
    "map_rgb",
    "plot_curvature",
    "plot_layer",
    "plot_map",
    "plot_route",
    "plot_surface_3d",
    "route_title",
    "write_layer_figures",
    "write_route_figure",
]

#: One curve of :func:`plot_curvature`: label, arc length s (m), signed curvature
#: κ (1/m, ±inf at a kink), and whether it is a smoothed path (drawn solid).
CurvatureSeries = tuple[str, npt.ArrayLike, npt.ArrayLike, bool]

_FIGSIZE = (7.5, 6.0)
_FORWARD = (0.0, 0.9, 0.95, 0.5)  # cyan, as the paper's searched cells
_BACKWARD = (0.45, 0.65, 1.0, 0.5)
_SMOOTH_COLOUR = "#1f3cff"
_VIOLATION_COLOUR = "#ff1010"
_RAW_COLOURS = ("#d62728", "#2ca02c", "#9467bd", "#7f7f7f", "#ff7f0e")


def plot_route(
    terrain: Terrain,
    result: PlanResult,
    smoothed: SmoothedPath | None = None,
    ax: Axes | None = None,
    *,
    title: str | None = None,
    legend: bool = True,
) -> Axes:
    """The route over the hillshaded map: searched cells (cyan forward, light blue
    backward), the grid path in red, the smoothed path in blue with its key nodes,
    the samples that fail a check (violations) as red crosses, start, via and goal
    markers; the legend lists the terrain classes, nodata and the hatched cells
    as well."""
    ax = new_axes(ax, _FIGSIZE)
    plot_map(terrain, ax, legend=False)
    dem = terrain.dem
    if result.closed_by is not None and result.closed_by.any():
        overlay = np.zeros((*terrain.shape, 4))
        overlay[(result.closed_by & 1) > 0] = _FORWARD
        overlay[result.closed_by == 2] = _BACKWARD
        ax.imshow(
            overlay,
            extent=dem.plot_extent,
            origin="upper",
            interpolation="nearest",
            aspect=dem.plot_aspect,
        )
        ax.plot([], [], "s", color=_FORWARD[:3], label="searched cells")
    path = dem.cell_to_plot(result.cells)
    ax.plot(path[:, 0], path[:, 1], "-", color="red", lw=1.6, label=f"{result.planner} grid path")
    if smoothed is not None:
        sxy = dem.xy_to_plot(smoothed.xy)
        ax.plot(
            sxy[:, 0],
            sxy[:, 1],
            "-",
            color=_SMOOTH_COLOUR,
            lw=2.0,
            label=f"smoothed ({smoothed.smoother})",
        )
        key = dem.cell_to_plot(smoothed.key_cells)
        ax.plot(
            key[:, 0],
            key[:, 1],
            "o--",
            color=_SMOOTH_COLOUR,
            lw=0.9,
            markerfacecolor="white",
            markeredgecolor=_SMOOTH_COLOUR,
            markersize=5,
            label="filtered (key nodes)",
        )
        if smoothed.violations:
            samples = np.array(sorted({v.sample for v in smoothed.violations}))
            kinds = sorted({v.kind for v in smoothed.violations})
            bad = dem.xy_to_plot(smoothed.xy[samples])
            ax.plot(
                bad[:, 0],
                bad[:, 1],
                "x",
                color=_VIOLATION_COLOUR,
                markersize=8,
                markeredgewidth=2.0,
                zorder=6,
                label=f"violations ({', '.join(kinds)})",
            )
    waypoints = getattr(result, "waypoints", None)
    if waypoints is not None and len(waypoints) > 2:
        via = dem.cell_to_plot(np.asarray(waypoints)[1:-1])
        ax.plot(
            via[:, 0],
            via[:, 1],
            "D",
            color="yellow",
            markersize=8,
            markeredgecolor="k",
            label="via",
        )
    for cell, marker, name in ((result.cells[0], "o", "start"), (result.cells[-1], "*", "goal")):
        x, y = dem.cell_to_plot(cell)
        ax.plot(x, y, marker, color="yellow", markersize=12, markeredgecolor="k", label=name)
    if title:
        ax.set_title(title)
    if legend:
        map_legend(terrain, ax)
    return ax


def route_title(result: PlanResult, smoothed: SmoothedPath | None = None) -> str:
    """The title of :func:`write_route_figure`: planner, search nodes, lengths and,
    when smoothed, key nodes and feasibility.

    >>> import offroad
    >>> sc = offroad.scenarios.paper(50)
    >>> route_title(offroad.plan(sc.terrain, sc.start, sc.goal)).split(":")[0]
    'bounded'
    """
    title = (
        f"{result.planner}: {result.search_nodes:,} search nodes, grid path {result.length_m:.1f} m"
    )
    if smoothed is not None:
        verdict = (
            "feasible"
            if smoothed.feasible
            else f"NOT feasible ({len(smoothed.violations)} violations)"
        )
        title += (
            f"\nsmoothed ({smoothed.smoother}) {smoothed.length_m:.1f} m, "
            f"{len(smoothed.key_cells)} key nodes, {verdict}"
        )
    return title


def write_route_figure(
    path: str | os.PathLike[str],
    terrain: Terrain,
    result: PlanResult,
    smoothed: SmoothedPath | None = None,
) -> Path:
    """Writes the :func:`plot_route` figure of one route as a PNG (`offroad plan --plot`)."""
    fig = new_figure((9, 7))
    plot_route(terrain, result, smoothed, fig.add_subplot(), title=route_title(result, smoothed))
    return save_png(fig, path)


def plot_curvature(
    series: Sequence[CurvatureSeries],
    ax: Axes | None = None,
    limit: float = 0.15,
) -> Axes:
    """|κ|(s) of each ``(label, s, kappa, smoothed)`` series (the paper's Fig. 12 panel):
    raw paths dashed, smoothed solid, the curvature limit (1/m) as a horizontal dashed
    line. Unbounded curvature (a kink) is drawn at the top of the axes and marked ×."""
    ax = new_axes(ax, _FIGSIZE)
    curves = [
        (label, np.asarray(s, dtype=np.float64), np.abs(np.asarray(k, dtype=np.float64)), smooth)
        for label, s, k, smooth in series
    ]
    finite = [k[np.isfinite(k)] for _, _, k, _ in curves]
    top = max([1.0, *(float(f.max()) for f in finite if f.size)]) * 1.1
    raw_colours = itertools.cycle(_RAW_COLOURS)
    for label, s, k, is_smooth in curves:
        kinks = ~np.isfinite(k)
        k = np.where(kinks, top, k)
        colour = _SMOOTH_COLOUR if is_smooth else next(raw_colours)
        ax.plot(
            s,
            k,
            "-" if is_smooth else "--",
            color=colour,
            lw=1.8 if is_smooth else 1.0,
            label=label,
        )
        if kinks.any():
            ax.plot(s[kinks], k[kinks], "x", color=colour, markersize=8, label=f"{label}: κ = ∞")
    ax.axhline(limit, color="k", ls="--", lw=1.2, label=f"limit {limit:g} 1/m")
    ax.set_ylim(0, top * 1.02)
    ax.set_xlabel("arc length s (m)")
    ax.set_ylabel("|κ| (1/m)")
    ax.legend(fontsize=7, loc="upper right")
    return ax

"""Route figures and the paper's Figures 5-12, drawn over `offroad.plot.plot_map`.

With `offroad.plot`, the only module that imports matplotlib (STYLE habit 7), and
only lazily, inside functions. Functions that draw one panel take an ``ax`` and
return it; the ``write_*`` functions draw on standalone ``Figure`` objects
(rendered by Agg, pyplot untouched) and write each PNG atomically (temp file +
``os.replace``).
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from offroad._atomic import atomic_path

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from offroad.paper import PaperResults
    from offroad.planning import PlanResult
    from offroad.smoothing import SmoothedPath
    from offroad.terrain import Terrain

__all__ = [
    "FIGURES",
    "plot_curvature",
    "plot_efficiency",
    "plot_route",
    "write_figures",
    "write_route_figure",
]

#: The files `write_figures` writes, with their captions (linked from paper-results.md).
FIGURES: tuple[tuple[str, str], ...] = (
    ("fig05_astar-2d.png", "Fig. 5 style: A* (2-D, obstacles only); searched cells in cyan"),
    ("fig06_astar-3d.png", "Fig. 6 style: 3D-A*"),
    ("fig07_ta-astar.png", "Fig. 7 style: TA-A*"),
    (
        "fig08_ta-bvns.png",
        "Fig. 8 style: TA-BVNS-A* (forward search cyan, backward search light blue)",
    ),
    ("fig08b_optimal.png", "Beyond the paper: the exact optimal path on the same cost"),
    (
        "fig10_smoothing.png",
        "Fig. 10 style: TA-BVNS-A* before (red) and after filtering + smoothing (blue)",
    ),
    (
        "fig11_efficiency.png",
        "Fig. 11 style: time (bars, ± std, log scale) and search nodes (log, right axis)",
    ),
    (
        "fig12_curvature.png",
        "Fig. 12 style: curvature |κ|(s) of the raw grid paths and the smoothed path",
    ),
)
_PLANNER_FIGURES = {"astar-2d": 0, "astar-3d": 1, "ta-astar": 2, "ta-bvns": 3, "optimal": 4}
_FORWARD = (0.0, 0.9, 0.95, 0.5)  # cyan, as the paper's searched cells
_BACKWARD = (0.45, 0.65, 1.0, 0.5)
_COLOURS = {
    "astar-2d": "#7f7f7f",
    "astar-3d": "#d62728",
    "ta-astar": "#2ca02c",
    "ta-bvns": "#9467bd",
    "optimal": "#ff7f0e",
    "ta-bvns (filtered)": "#1f77b4",
}


def _new_axes(ax: Axes | None) -> Axes:
    if ax is not None:
        return ax
    import matplotlib.pyplot as plt

    _, new = plt.subplots(figsize=(7.5, 6))
    return new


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
    start and goal markers."""
    from offroad.plot import plot_map

    ax = _new_axes(ax)
    plot_map(terrain, ax, legend=False)
    dem = terrain.dem
    if result.closed_by is not None and result.closed_by.any():
        overlay = np.zeros((*terrain.shape, 4))
        overlay[(result.closed_by & 1) > 0] = _FORWARD
        overlay[result.closed_by == 2] = _BACKWARD
        ax.imshow(overlay, extent=dem.plot_extent, origin="upper", interpolation="nearest")
        ax.plot([], [], "s", color=_FORWARD[:3], label="searched cells")
    path = dem.cell_to_plot(result.cells)
    ax.plot(path[:, 0], path[:, 1], "-", color="red", lw=1.6, label=f"{result.planner} grid path")
    if smoothed is not None:
        sxy = dem.xy_to_plot(smoothed.xy)
        ax.plot(
            sxy[:, 0],
            sxy[:, 1],
            "-",
            color="#1f3cff",
            lw=2.0,
            label=f"smoothed ({smoothed.smoother})",
        )
        key = dem.cell_to_plot(smoothed.key_cells)
        ax.plot(
            key[:, 0],
            key[:, 1],
            "o--",
            color="#1f3cff",
            lw=0.9,
            markerfacecolor="white",
            markeredgecolor="#1f3cff",
            markersize=5,
            label="filtered (key nodes)",
        )
    for cell, marker, name in ((result.cells[0], "o", "start"), (result.cells[-1], "*", "goal")):
        x, y = dem.cell_to_plot(cell)
        ax.plot(x, y, marker, color="yellow", markersize=12, markeredgecolor="k", label=name)
    if title:
        ax.set_title(title)
    if legend:
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    return ax


def _save(fig: Figure, path: str | os.PathLike[str]) -> Path:
    target = Path(path)
    with atomic_path(target) as tmp:
        fig.savefig(tmp, format="png", dpi=110, bbox_inches="tight")
    return target


def write_route_figure(
    path: str | os.PathLike[str],
    terrain: Terrain,
    result: PlanResult,
    smoothed: SmoothedPath | None = None,
) -> Path:
    """Writes the :func:`plot_route` figure of one route as a PNG (`offroad plan --plot`)."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(9, 7))
    title = (
        f"{result.planner}: {result.search_nodes:,} search nodes, grid path {result.length_m:.1f} m"
    )
    if smoothed is not None:
        title += (
            f"\nsmoothed ({smoothed.smoother}) {smoothed.length_m:.1f} m, "
            f"{len(smoothed.key_cells)} key nodes, "
            + (
                "feasible"
                if smoothed.feasible
                else f"NOT feasible ({len(smoothed.violations)} violations)"
            )
        )
    plot_route(terrain, result, smoothed, fig.add_subplot(), title=title)
    return _save(fig, path)


def plot_efficiency(rows: Sequence[dict[str, Any]], ax: Axes | None = None) -> Axes:
    """Fig. 11: grouped bars of mean time (± std error bars) per map size and planner on
    the left axis, search nodes on a log right axis."""
    ax = _new_axes(ax)
    sizes = sorted({r["map_size_m"] for r in rows})
    planners = list(dict.fromkeys(r["planner"] for r in rows))
    width = 0.8 / len(planners)
    x = np.arange(len(sizes))
    right = ax.twinx()
    for i, p in enumerate(planners):
        by = {r["map_size_m"]: r for r in rows if r["planner"] == p}
        mean = np.array([by[s]["time_ms_mean"] if s in by else np.nan for s in sizes])
        std = np.array([by[s]["time_ms_std"] if s in by else np.nan for s in sizes])
        label = by[sizes[0]]["label"] if sizes[0] in by else p
        ax.bar(
            x + (i - (len(planners) - 1) / 2) * width,
            mean,
            width,
            yerr=std,
            capsize=3,
            color=_COLOURS.get(p, None),
            label=label,
            alpha=0.85,
        )
        if p != "ta-bvns (filtered)":  # the same search as ta-bvns
            nodes = [by[s]["search_nodes"] if s in by else np.nan for s in sizes]
            right.plot(x, nodes, "o--", color=_COLOURS.get(p, "k"), lw=1.2, markeredgecolor="k")
    ax.set_yscale("log")
    ax.set_xticks(x, [f"{s} × {s}" for s in sizes])
    ax.set_xlabel("map size (m)")
    ax.set_ylabel("mean time (ms), bars ± std")
    right.set_yscale("log")
    right.set_ylabel("search nodes (dashed, log)")
    handles, labels = ax.get_legend_handles_labels()
    (nodes_line,) = right.plot([], [], "o--", color="k", lw=1.2, label="search nodes (right axis)")
    ax.legend(
        [*handles, nodes_line], [*labels, "search nodes (right axis)"], loc="upper left", fontsize=8
    )
    ax.set_title("Computational efficiency across map scales")
    return ax


def plot_curvature(
    series: Sequence[tuple[str, np.ndarray, np.ndarray, bool]],
    ax: Axes | None = None,
    limit: float = 0.15,
) -> Axes:
    """Fig. 12 panel: |κ|(s) of each `(label, s, kappa, smoothed)` series, raw paths dashed,
    smoothed solid, and the curvature limit as a horizontal dashed line. Unbounded
    curvature (a kink) is drawn at the top of the axes and marked ×."""
    ax = _new_axes(ax)
    finite = [np.abs(k[np.isfinite(k)]) for _, _, k, _ in series]
    top = max([1.0, *(float(f.max()) for f in finite if f.size)]) * 1.1
    raw_colours = iter(["#d62728", "#2ca02c", "#9467bd", "#7f7f7f", "#ff7f0e"])
    for label, s, kappa, is_smooth in series:
        k = np.abs(np.asarray(kappa, dtype=np.float64))
        kinks = ~np.isfinite(k)
        k = np.where(kinks, top, k)
        colour = "#1f3cff" if is_smooth else next(raw_colours)
        ax.plot(
            s,
            k,
            "-" if is_smooth else "--",
            color=colour,
            lw=1.8 if is_smooth else 1.0,
            label=label,
        )
        if kinks.any():
            ax.plot(
                np.asarray(s)[kinks],
                k[kinks],
                "x",
                color=colour,
                markersize=8,
                label=f"{label}: κ = ∞",
            )
    ax.axhline(limit, color="k", ls="--", lw=1.2, label=f"limit {limit:g} 1/m")
    ax.set_ylim(0, top * 1.02)
    ax.set_xlabel("arc length s (m)")
    ax.set_ylabel("|κ| (1/m)")
    ax.legend(fontsize=7, loc="upper right")
    return ax


def _panels(n: int) -> tuple[Figure, list[Axes]]:
    from matplotlib.figure import Figure

    fig = Figure(figsize=(6.2 * n, 5.6), layout="constrained")
    return fig, [fig.add_subplot(1, n, i + 1) for i in range(n)]


def _panel_title(i: int, size: int, extra: str) -> str:
    return f"({'abcdefgh'[i]}) {size} m × {size} m map: {extra}"


def write_figures(results: PaperResults, out_dir: str | os.PathLike[str]) -> list[Path]:
    """Writes the figures of :data:`FIGURES` for `results` (`offroad.paper.measure_paper`)
    into `out_dir`; returns their paths."""
    from offroad.metrics import evaluate

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    sizes = sorted(results.maps)
    written = []
    for planner, idx in _PLANNER_FIGURES.items():
        fig, axes = _panels(len(sizes))
        for i, (ax, size) in enumerate(zip(axes, sizes, strict=True)):
            m = results.maps[size]
            r = m.plans[planner]
            plot_route(
                m.scenario.terrain,
                r,
                ax=ax,
                legend=i == len(sizes) - 1,
                title=_panel_title(i, size, f"{r.search_nodes:,} nodes, {r.length_m:.1f} m"),
            )
        written.append(_save(fig, out / FIGURES[idx][0]))
    fig, axes = _panels(len(sizes))
    for i, (ax, size) in enumerate(zip(axes, sizes, strict=True)):
        m = results.maps[size]
        sp = m.smoothed
        plot_route(
            m.scenario.terrain,
            m.plans["ta-bvns"],
            sp,
            ax=ax,
            legend=i == len(sizes) - 1,
            title=_panel_title(
                i,
                size,
                f"{len(sp.key_cells)} key nodes, {sp.length_m:.1f} m, "
                f"{'feasible' if sp.feasible else 'NOT feasible'}",
            ),
        )
    written.append(_save(fig, out / FIGURES[5][0]))
    from matplotlib.figure import Figure

    fig = Figure(figsize=(10, 6), layout="constrained")
    plot_efficiency(results.rows, fig.add_subplot())
    written.append(_save(fig, out / FIGURES[6][0]))
    fig, axes = _panels(len(sizes))
    limit = float(results.meta.get("vehicle", {}).get("max_curvature_per_m", 0.15))
    for i, (ax, size) in enumerate(zip(axes, sizes, strict=True)):
        m = results.maps[size]
        t = m.scenario.terrain
        series = []
        for p in ("astar-3d", "ta-astar", "ta-bvns"):
            pm = evaluate(t, m.plans[p])
            series.append((f"{p} (raw)", pm.profile_s, pm.profile_kappa, False))
        series.append(("ta-bvns smoothed", m.smoothed.s, m.smoothed.curvature, True))
        plot_curvature(series, ax, limit=limit)
        ax.set_title(_panel_title(i, size, "curvature"))
    written.append(_save(fig, out / FIGURES[7][0]))
    return written

"""The paper's Figures 5-12 on our maps, drawn from :class:`PaperResults`.

Fig. 5-8 (one figure per planner, a panel per map), Fig. 10 (TA-BVNS-A* before
and after filtering + smoothing), Fig. 11 (computational efficiency) and Fig. 12
(curvature). The panels are :func:`offroad.plot.plot_route` and
:func:`offroad.plot.plot_curvature`; :func:`plot_efficiency` is the one chart of
its own. matplotlib is imported inside functions only (through
:mod:`offroad._figure`); :func:`write_figures` draws on standalone figures
rendered by Agg and writes each PNG atomically.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from offroad._figure import new_axes, new_figure, save_png
from offroad.errors import InvalidInputError
from offroad.metrics import evaluate
from offroad.paper.published import FILTERED
from offroad.plot import CurvatureSeries, plot_curvature, plot_route

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from offroad.paper.measure import PaperResults

__all__ = [
    "FIGURES",
    "plot_curvature_panels",
    "plot_distributions",
    "plot_efficiency",
    "plot_planner_panels",
    "plot_smoothing_panels",
    "write_figures",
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
    (
        "fig13_distributions.png",
        "Beyond the paper: search nodes (log) and J gap to the optimum over all maps of each "
        "size, TA-BVNS-A* ablations included (boxes: quartiles and median, whiskers: min-max)",
    ),
)
#: The planner each of the first five figures shows (its index in FIGURES).
_PLANNER_FIGURES = {"astar-2d": 0, "astar-3d": 1, "ta-astar": 2, "ta-bvns": 3, "optimal": 4}
_SMOOTHING_FIGURE, _EFFICIENCY_FIGURE, _CURVATURE_FIGURE, _DISTRIBUTION_FIGURE = 5, 6, 7, 8
#: The raw paths of Fig. 12, beside the smoothed TA-BVNS-A* path.
_CURVATURE_PLANNERS = ("astar-3d", "ta-astar", "ta-bvns")
#: The rows of Fig. 11: the paper's planners, ours and the filtered row (no ablations).
_EFFICIENCY_ROWS = (*_PLANNER_FIGURES, FILTERED)
_COLOURS = {
    "astar-2d": "#7f7f7f",
    "astar-3d": "#d62728",
    "ta-astar": "#2ca02c",
    "ta-bvns": "#9467bd",
    "optimal": "#ff7f0e",
    FILTERED: "#1f77b4",
}


def plot_efficiency(rows: Sequence[dict[str, Any]], ax: Axes | None = None) -> Axes:
    """Fig. 11: grouped bars of mean time (± std error bars) per map size and planner on
    the left axis, search nodes on a log right axis."""
    ax = new_axes(ax, (7.5, 6.0))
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
        if p != FILTERED:  # the same search as ta-bvns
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


#: The rows of Fig. 13 (the filtered row searches as TA-BVNS-A*; its nodes are the same).
DISTRIBUTION_ROWS: tuple[str, ...] = (
    "astar-3d",
    "ta-astar",
    "ta-bvns",
    "ta-bvns w/o bidirectional",
    "ta-bvns w/o variable neighbourhood",
    "ta-bvns w/o exponential weighting",
    "optimal",
)
_DISTRIBUTION_COLOURS = {
    "ta-bvns w/o bidirectional": "#c5b0d5",
    "ta-bvns w/o variable neighbourhood": "#8c564b",
    "ta-bvns w/o exponential weighting": "#e377c2",
}


def plot_distributions(
    map_rows: Sequence[dict[str, Any]],
    key: str,
    ax: Axes | None = None,
    rows: Sequence[str] = DISTRIBUTION_ROWS,
    log: bool = False,
) -> Axes:
    """Fig. 13: one box per row of `rows` and map size, of `key` over the maps in
    `map_rows` (per-map rows); the box spans the quartiles with the median, the
    whiskers the min and max (numpy's linear quantiles, as the tables)."""
    ax = new_axes(ax, (9.0, 5.0))
    sizes = sorted({r["map_size_m"] for r in map_rows})
    present = [n for n in rows if any(r["planner"] == n for r in map_rows)]
    width = 0.8 / max(len(present), 1)
    for i, name in enumerate(present):
        pos, data = [], []
        for j, size in enumerate(sizes):
            xs = [
                float(r[key]) for r in map_rows if r["planner"] == name and r["map_size_m"] == size
            ]
            if xs:
                pos.append(j + (i - (len(present) - 1) / 2) * width)
                data.append(xs)
        colour = _COLOURS.get(name) or _DISTRIBUTION_COLOURS.get(name, "#bbbbbb")
        parts = ax.boxplot(
            data,
            positions=pos,
            widths=width * 0.85,
            whis=(0, 100),
            patch_artist=True,
            manage_ticks=False,
            medianprops={"color": "k"},
        )
        for k, box in enumerate(parts["boxes"]):
            box.set_facecolor(colour)
            box.set_label(name if k == 0 else "_" + name)  # one legend entry per row
    if log:
        ax.set_yscale("log")
    ax.set_xticks(range(len(sizes)), [f"{s} × {s}" for s in sizes])
    ax.set_xlabel("map size (m)")
    return ax


def _panel_title(i: int, size: int, extra: str) -> str:
    return f"({'abcdefgh'[i]}) {size} m × {size} m map: {extra}"


def _sizes(results: PaperResults, axes: Sequence[Axes]) -> list[int]:
    """The measured map sizes, smallest first, one per axes."""
    sizes = sorted(results.maps)
    if len(sizes) != len(axes):
        raise InvalidInputError(f"{len(sizes)} maps need {len(sizes)} axes, got {len(axes)}")
    return sizes


def plot_planner_panels(results: PaperResults, planner: str, axes: Sequence[Axes]) -> None:
    """Fig. 5-8: `planner`'s route and searched cells on each map, one per axes
    (smallest map first); the legend on the last panel."""
    sizes = _sizes(results, axes)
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


def plot_smoothing_panels(results: PaperResults, axes: Sequence[Axes]) -> None:
    """Fig. 10: TA-BVNS-A*'s grid path and its filtered + smoothed path on each map."""
    sizes = _sizes(results, axes)
    for i, (ax, size) in enumerate(zip(axes, sizes, strict=True)):
        m = results.maps[size]
        sp = m.smoothed
        verdict = "feasible" if sp.feasible else "NOT feasible"
        plot_route(
            m.scenario.terrain,
            m.plans["ta-bvns"],
            sp,
            ax=ax,
            legend=i == len(sizes) - 1,
            title=_panel_title(
                i, size, f"{len(sp.key_cells)} key nodes, {sp.length_m:.1f} m, {verdict}"
            ),
        )


def plot_curvature_panels(results: PaperResults, axes: Sequence[Axes]) -> None:
    """Fig. 12: |κ|(s) of the raw 3D-A*, TA-A* and TA-BVNS-A* paths and of the smoothed
    TA-BVNS-A* path on each map, against the vehicle's curvature limit."""
    sizes = _sizes(results, axes)
    limit = float(results.meta.get("vehicle", {}).get("max_curvature_per_m", 0.15))
    for i, (ax, size) in enumerate(zip(axes, sizes, strict=True)):
        m = results.maps[size]
        t = m.scenario.terrain
        series: list[CurvatureSeries] = []
        for p in _CURVATURE_PLANNERS:
            pm = evaluate(t, m.plans[p])
            series.append((f"{p} (raw)", pm.profile_s, pm.profile_kappa, False))
        series.append(("ta-bvns smoothed", m.smoothed.s, m.smoothed.curvature, True))
        plot_curvature(series, ax, limit=limit)
        ax.set_title(_panel_title(i, size, "curvature"))


def _panels(n: int) -> tuple[Figure, list[Axes]]:
    fig = new_figure((6.2 * n, 5.6), constrained=True)
    return fig, [fig.add_subplot(1, n, i + 1) for i in range(n)]


def write_figures(results: PaperResults, out_dir: str | os.PathLike[str]) -> list[Path]:
    """Writes the figures of :data:`FIGURES` for `results`
    (:func:`offroad.paper.measure.measure_paper`) into `out_dir`; returns their paths."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    n = len(results.maps)
    written = []
    for planner, idx in _PLANNER_FIGURES.items():
        fig, axes = _panels(n)
        plot_planner_panels(results, planner, axes)
        written.append(save_png(fig, out / FIGURES[idx][0]))
    fig, axes = _panels(n)
    plot_smoothing_panels(results, axes)
    written.append(save_png(fig, out / FIGURES[_SMOOTHING_FIGURE][0]))
    fig = new_figure((10, 6), constrained=True)
    plot_efficiency(
        [r for r in results.rows if r["planner"] in _EFFICIENCY_ROWS], fig.add_subplot()
    )
    written.append(save_png(fig, out / FIGURES[_EFFICIENCY_FIGURE][0]))
    fig, axes = _panels(n)
    plot_curvature_panels(results, axes)
    written.append(save_png(fig, out / FIGURES[_CURVATURE_FIGURE][0]))
    written.append(_write_distributions(results, out / FIGURES[_DISTRIBUTION_FIGURE][0]))
    return written


def _write_distributions(results: PaperResults, path: Path) -> Path:
    fig = new_figure((14, 5.6), constrained=True)
    nodes, gap = fig.add_subplot(1, 2, 1), fig.add_subplot(1, 2, 2)
    rows = results.map_rows or results.rows
    maps = len({r["seed"] for r in rows})
    plot_distributions(rows, "search_nodes", nodes, log=True)
    nodes.set_ylabel("search nodes (log)")
    nodes.set_title(f"(a) search nodes over {maps} maps per size")
    plot_distributions(rows, "optimality_gap", gap, rows=(*DISTRIBUTION_ROWS[:-1], FILTERED))
    gap.set_ylabel("J / J_optimal - 1")
    gap.set_title(f"(b) J gap to the exact optimum over {maps} maps per size")
    handles, labels = nodes.get_legend_handles_labels()
    h2, l2 = gap.get_legend_handles_labels()
    for h, lab in zip(h2, l2, strict=True):
        if lab not in labels:
            handles.append(h)
            labels.append(lab)
    fig.legend(handles, labels, loc="outside lower center", ncols=4, fontsize=8)
    return save_png(fig, path)

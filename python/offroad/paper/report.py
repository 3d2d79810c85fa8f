"""The paper's results as documents: the versioned JSON document and
``paper-results.md`` (our Tables 2-4 beside the published values, every metric,
the discussion and the figures).

Nothing here measures: every number comes from the rows and metadata that
:func:`offroad.paper.measure.measure_paper` recorded (or that a saved
``paper-results.json`` holds), and every sentence of the discussion, the
remark on the machine included, is written from them.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from offroad import _atomic
from offroad.paper.figures import FIGURES
from offroad.paper.published import FILTERED, PUBLISHED, PUBLISHED_SIZES_M
from offroad.routes import SCHEMA_VERSION

__all__ = [
    "machine_remark",
    "paper_document",
    "results_markdown",
    "write_results_markdown",
]


def _json_value(v: Any) -> Any:
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return v


def paper_document(rows: Sequence[dict[str, Any]], meta: dict[str, Any]) -> dict[str, Any]:
    """The versioned `offroad paper --json` document (schema `paper.schema.json`);
    non-finite numbers (an unbounded curvature at a corner) become null."""
    return {
        "schema": "offroad.paper",
        "schema_version": SCHEMA_VERSION,
        "meta": meta,
        "rows": [{k: _json_value(v) for k, v in r.items()} for r in rows],
    }


def write_results_markdown(
    rows: Sequence[dict[str, Any]],
    meta: dict[str, Any],
    path: str | os.PathLike[str],
    figures_dir: str | os.PathLike[str] | None = None,
) -> Path:
    """Writes `paper-results.md`: our Tables 2-4 beside the published values, the full
    table, a discussion and links to the figures in `figures_dir` (default: beside)."""
    target = Path(path)
    fig = Path(figures_dir) if figures_dir is not None else target.parent
    rel = os.path.relpath(fig, target.parent)
    prefix = "" if rel == "." else rel.replace(os.sep, "/") + "/"
    return _atomic.write_text(target, results_markdown(rows, meta, prefix))


def _f(v: Any, digits: int = 2) -> str:
    if v is None:
        return "–"
    if isinstance(v, bool):
        return "yes" if v else "**no**"
    if isinstance(v, int):
        return f"{v:,}"
    if not math.isfinite(v):
        return "∞"
    return f"{v:,.{digits}f}"


def _pm(mean: float, std: float) -> str:
    return f"{_f(mean, 3)} ± {_f(std, 3)}"


def _table(
    rows: Sequence[dict[str, Any]], planners: Sequence[str], cols: Sequence[str]
) -> list[str]:
    """A paper-vs-ours table; `cols` among time, slope, steering, nodes, length."""
    head = {
        "time": "time (ms)",
        "slope": "max slope (%)",
        "steering": "max steering (°)",
        "nodes": "search nodes",
        "length": "length (m)",
    }
    out = [
        "| map (m) | algorithm | " + " | ".join(f"{head[c]} paper | ours" for c in cols) + " |",
        "|---|---|" + "---:|---:|" * len(cols),
    ]
    for r in rows:
        if r["planner"] not in planners:
            continue
        pub = PUBLISHED.get((r["map_size_m"], r["planner"]))
        cells = []
        for c in cols:
            if c == "time":
                cells += [
                    _pm(pub[0], pub[1]) if pub else "–",
                    _pm(r["time_ms_mean"], r["time_ms_std"]),
                ]
            elif c == "slope":
                cells += [_f(pub[2] if pub else None), _f(r["max_slope_percent"])]
            elif c == "steering":
                cells += [_f(pub[3] if pub else None), _f(r["max_steering_deg"])]
            elif c == "nodes":
                cells += [_f(pub[4] if pub else None), _f(r["search_nodes"])]
            else:
                cells += [_f(pub[5] if pub else None), _f(r["path_length_m"])]
        out.append(
            f"| {r['map_size_m']} × {r['map_size_m']} | {r['label']} | " + " | ".join(cells) + " |"
        )
    return out


def _full_table(rows: Sequence[dict[str, Any]]) -> list[str]:
    out = [
        "| map (m) | planner | time (ms) | nodes | length 2D / 3D (m) | max slope (%) "
        "| max turn (°) "
        "| wheel steering (°) | κ max (1/m) | J | gap to optimal | min clearance (m) | feasible |",
        "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|:---:|",
    ]
    for r in rows:
        out.append(
            f"| {r['map_size_m']} | {r['planner']} | {_pm(r['time_ms_mean'], r['time_ms_std'])} "
            f"| {_f(r['search_nodes'])} | {_f(r['path_length_m'])} / {_f(r['path_length_3d_m'])} "
            f"| {_f(r['max_slope_percent'])} | {_f(r['max_turn_deg'], 1)} "
            f"| {_f(r['front_wheel_steering_deg'], 1)} "
            f"| {_f(r['max_curvature'], 3)} | {_f(r['cost_j'], 1)} | {r['optimality_gap']:+.1%} "
            f"| {_f(r['min_clearance_m'])} | {_f(r['feasible'])} |"
        )
    return out


def _change(a: float, b: float) -> str:
    return f"{b / a - 1:+.1%}".replace("-", "−")


def _ratio_text(rows: Sequence[dict[str, Any]], a: str, b: str, key: str) -> str:
    """The relative change of `key` from planner a to planner b on each map, ours."""
    parts = []
    for size in sorted({r["map_size_m"] for r in rows}):
        ra = next((r for r in rows if r["map_size_m"] == size and r["planner"] == a), None)
        rb = next((r for r in rows if r["map_size_m"] == size and r["planner"] == b), None)
        if ra and rb and ra[key]:
            parts.append(f"{size} m: {_change(ra[key], rb[key])}")
    return ", ".join(parts)


def _fewer(rows: Sequence[dict[str, Any]], a: str, b: str, key: str) -> str:
    """'k/n': on how many maps planner b has a lower `key` than planner a."""
    pairs = [
        (ra[key], rb[key])
        for ra in rows
        if ra["planner"] == a
        for rb in rows
        if rb["planner"] == b and rb["map_size_m"] == ra["map_size_m"]
    ]
    return f"{sum(vb < va for va, vb in pairs)}/{len(pairs)}"


def _published_ratio(a: str, b: str, idx: int) -> str:
    """The relative change of column `idx` of :data:`PUBLISHED` from planner a to b."""
    parts = []
    for size in PUBLISHED_SIZES_M:
        va, vb = PUBLISHED[(size, a)][idx], PUBLISHED[(size, b)][idx]
        if va is not None and vb is not None:
            parts.append(f"{size} m: {_change(va, vb)}")
    return ", ".join(parts)


def _per_map(
    rows: Sequence[dict[str, Any]], planner: str, fmt: Callable[[dict[str, Any]], str]
) -> str:
    return ", ".join(f"{r['map_size_m']} m: {fmt(r)}" for r in rows if r["planner"] == planner)


def machine_remark(meta: dict[str, Any]) -> str:
    """What the run's metadata says about the machine and how busy it was: CPU, cores
    and the 1-minute load average before and after measuring, and what that means for
    the spread of the times. Metadata without a load (an older run, or an OS that
    reports none) says so.

    >>> import textwrap
    >>> meta = {"host": "vm", "cpu": "Xeon", "cpu_count": 2,
    ...         "load_avg_1m_start": 0.1, "load_avg_1m_end": 1.1}
    >>> print(textwrap.fill(machine_remark(meta), 80))
    Measured on host `vm` (Xeon, 2 cores); the 1-minute load average was 0.10 before
    measuring and 1.10 after (this run included): the machine was otherwise idle.
    """
    cores = meta.get("cpu_count")
    where = f"host `{meta.get('host', '?')}` ({meta.get('cpu', 'unknown CPU')}"
    where += f", {cores} cores)" if cores else ")"
    start, end = meta.get("load_avg_1m_start"), meta.get("load_avg_1m_end")
    if start is None:
        return (
            f"Measured on {where}; the run recorded no load average, so whether other "
            "work shared the machine is not known."
        )
    after = f" and {end:.2f} after (this run included)" if end is not None else ""
    load = f"the 1-minute load average was {start:.2f} before measuring{after}"
    # The load before measuring is other work alone: half a core or more of it
    # competes with the timed searches.
    if start < 0.5:
        return f"Measured on {where}; {load}: the machine was otherwise idle."
    share = f" of its {cores} cores" if cores else ""
    return (
        f"Measured on {where}; {load}: other work kept about {start:.1f}{share} busy, "
        "which can inflate the std of the slower searches."
    )


def _discussion(
    rows: Sequence[dict[str, Any]], wheelbase: float, kmax: float, machine: str
) -> list[str]:
    """The bullets of 'where we agree and where we differ', every number from `rows`;
    `machine` is the :func:`machine_remark` of the run."""
    filtered = [r for r in rows if r["planner"] == FILTERED]
    bad = [
        f"{r['map_size_m']} m ({r['violations']} failing samples)"
        for r in filtered
        if not r["feasible"]
    ]
    ratios = [
        PUBLISHED[(r["map_size_m"], r["planner"])][0] / r["time_ms_mean"]
        for r in rows
        if (r["map_size_m"], r["planner"]) in PUBLISHED and r["time_ms_mean"] > 0
    ]
    speed = f"{min(ratios):,.0f}× to {max(ratios):,.0f}×" if ratios else "not comparable to"
    limit_deg = math.degrees(math.atan(wheelbase * kmax))
    turns = _per_map(rows, "ta-bvns", lambda r: f"{r['max_turn_deg']:.1f}°")
    steer = _per_map(rows, FILTERED, lambda r: f"{r['max_steering_deg']:.1f}°")
    gaps = _per_map(rows, "ta-bvns", lambda r: f"{r['optimality_gap']:+.1%}")
    feasible = (
        f"Our smoothed path is *not* feasible on {', '.join(bad)}: where no Bézier factor "
        "passes every check the segment is kept and the result says so (D12); the paper "
        "reports no such case."
        if bad
        else "Every smoothed path passes every check (D12)."
    )
    return [
        "- **Search nodes.** TA-BVNS-A* against TA-A*: ours "
        f"{_ratio_text(rows, 'ta-astar', 'ta-bvns', 'search_nodes')}; the paper "
        f"{_published_ratio('ta-astar', 'ta-bvns', 4)}. TA-A* against 3D-A*: ours "
        f"{_ratio_text(rows, 'astar-3d', 'ta-astar', 'search_nodes')}; the paper "
        f"{_published_ratio('astar-3d', 'ta-astar', 4)}. The paper's direction (fewer nodes "
        f"each step) holds on {_fewer(rows, 'ta-astar', 'ta-bvns', 'search_nodes')} of our "
        f"maps for TA-BVNS-A* and on {_fewer(rows, 'astar-3d', 'ta-astar', 'search_nodes')} "
        "for TA-A*; the sizes of the reductions depend on the map and are not expected to match.",
        "- **Max slope.** TA-A* against 3D-A*: ours "
        f"{_ratio_text(rows, 'astar-3d', 'ta-astar', 'max_slope_percent')}; the paper "
        f"{_published_ratio('astar-3d', 'ta-astar', 2)}: lower on all three of the paper's "
        f"maps, on {_fewer(rows, 'astar-3d', 'ta-astar', 'max_slope_percent')} of ours. TA-A* "
        "does not minimise the max slope; it pays slope through the D4 cost and the potential "
        "field, so it may cross a steeper cell to avoid a costlier surface or a hazard.",
        "- **Path cost.** The paper reports lengths only. On the cost it optimises, TA-BVNS-A* "
        f"is above the exact optimum by {gaps}: fewer nodes are bought with a costlier path, "
        "the trade-off the paper names in Sec. 4.2, here measured rather than stated.",
        "- **Steering.** Raw grid paths turn sharply at corners, as in the paper (45° or 90° "
        f"there; our TA-BVNS-A* max turn {turns}, its 11/13-neighbourhood moves (D10) allow "
        f"other angles). After filtering and smoothing our front-wheel angle is {steer} "
        f"(paper: 33.68°, 31.36°, 32.60°). With L = {wheelbase:g} m a path within "
        f"κ_max = {kmax:g} 1/m needs at most atan(L·κ_max) = {limit_deg:.1f}°, so the paper's "
        "31–34° imply a longer wheelbase (the paper does not state it) or a smoothed "
        "curvature above its own 0.15 limit.",
        f"- **Feasibility.** {feasible}",
        "- **Time.** Absolute times are not comparable: our planners are Rust on the CPU above; "
        "the paper's implementation and machine are not stated. The paper's times are "
        f"{speed} ours on the rows both report. What can be compared is the ordering of the "
        f"planners on each map. {machine}",
    ]


def results_markdown(
    rows: Sequence[dict[str, Any]], meta: dict[str, Any], figure_prefix: str = ""
) -> str:
    """The text of `paper-results.md` (see :func:`write_results_markdown`)."""
    v = meta.get("vehicle", {})
    wheelbase = float(v.get("wheelbase_m", 2.8))
    kmax = float(v.get("max_curvature_per_m", 0.15))
    lines = [
        "# The paper's Tables 2-4 and Figures 5-12 on our maps",
        "",
        f"Generated by `offroad paper --runs {meta['runs']}` on {meta['date_utc']} "
        f"(commit `{meta.get('git_commit')}`, host `{meta['host']}`, CPU {meta['cpu']}, "
        f"{meta.get('cpu_count')} cores; seed {meta['seed']}). "
        f"Raw rows: `{figure_prefix}paper-results.json` "
        "(schema `offroad.paper`).",
        "",
        "The **paper** columns are the published values copied from Tables 2, 3 and 4 of "
        "Zhang et al., *Terrain-Adaptive Global Path Planning Method Based on Bidirectional "
        "Variable Neighborhood "
        "Search A\\**, Sec. 7. The **ours** columns are measured here on the maps of "
        "`offroad.scenarios.paper` (D14): the paper does not publish its maps, so ours are "
        "built to its description (1 m cells, start (5, 5), goal (N−5, N−5), hills, a lake, tree "
        "blocks, rough patches, Table 1 surfaces) but are *not* its maps. Equal numbers are not "
        "expected; the comparison is of trends.",
        "",
        f"Time is the mean ± sample std over {meta['runs']} runs (D15) of the core's search timer "
        "(the filtered row adds node filtering and smoothing); terrain layers are built once "
        "per map and not included. Nodes, lengths and costs are exact and were checked identical "
        "in every run. For raw grid paths *max steering* is the paper's reading, the largest "
        "turn angle at a grid "
        "corner (45° or 90°); for the filtered row it is the front-wheel angle atan(L·κ_max) with "
        f"L = {wheelbase:g} m (D13).",
        "",
        "## Table 2: 3D-A* and TA-A*",
        "",
        *_table(rows, ("astar-3d", "ta-astar"), ("time", "slope", "nodes", "length")),
        "",
        "## Table 3: TA-A* and TA-BVNS-A*",
        "",
        *_table(rows, ("ta-astar", "ta-bvns"), ("time", "nodes", "length")),
        "",
        "## Table 4: with TA-BVNS-A* (Filtered)",
        "",
        *_table(
            rows,
            ("astar-3d", "ta-astar", "ta-bvns", FILTERED),
            ("time", "steering", "nodes", "length"),
        ),
        "",
        "## Every planner, every metric (ours)",
        "",
        "J is the D4 terrain cost Σ Eq. (10) of the path; *gap* is J / J_optimal − 1 against "
        "the exact "
        "optimal planner on the same cost (the yardstick the paper lacks). A raw row is *feasible* "
        f"when its discrete curvature stays within κ_max = {kmax:g} 1/m; the filtered row "
        "when every "
        "smoothed sample passes the curvature, clearance, cost and collision checks (D12).",
        "",
        *_full_table(rows),
        "",
        "## Where we agree and where we differ",
        "",
        *_discussion(rows, wheelbase, kmax, machine_remark(meta)),
        "",
        "## Figures",
        "",
        *[f"- [{cap}]({figure_prefix}{name})" for name, cap in FIGURES],
        "",
        *[f"![{cap}]({figure_prefix}{name})" for name, cap in FIGURES],
        "",
    ]
    return "\n".join(lines)

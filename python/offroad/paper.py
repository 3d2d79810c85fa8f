"""The paper's experiments (Sec. 7) on our maps: measure, then build tables and figures.

Measuring is separate from table building (STYLE habit 10): :func:`measure_paper`
plans every paper scenario (D14) with every planner, times ``runs`` repetitions
(D15: mean ± std over 30 runs; nodes, paths and costs are deterministic and are
checked identical across the runs while they are timed) and keeps the plans for
the figures; :func:`run_paper` returns only its rows. :func:`write_results_markdown`
turns rows and metadata into ``paper-results.md`` beside the published numbers.

>>> from offroad import paper
>>> rows = paper.run_paper(runs=2, sizes=(50,))
>>> [r["planner"] for r in rows][-1]
'ta-bvns (filtered)'
>>> next(r for r in rows if r["planner"] == "optimal")["optimality_gap"]
0.0
"""

from __future__ import annotations

import datetime
import math
import os
import platform
import subprocess
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from offroad.errors import InternalError, InvalidParameterError

if TYPE_CHECKING:
    from offroad.config import Vehicle
    from offroad.planning import PlanResult
    from offroad.scenarios import Scenario
    from offroad.smoothing import SmoothedPath

__all__ = [
    "FILTERED",
    "LABELS",
    "PaperResults",
    "measure_paper",
    "paper_document",
    "path_row",
    "run_metadata",
    "run_paper",
    "write_results_markdown",
]

#: Name of the Table 4 row: TA-BVNS-A* search + node filtering (D11) + Bézier smoothing (D12).
FILTERED = "ta-bvns (filtered)"
#: The paper's name of each row.
LABELS: dict[str, str] = {
    "astar-2d": "A* (2D)",
    "astar-3d": "3D-A*",
    "ta-astar": "TA-A*",
    "ta-bvns": "TA-BVNS-A*",
    "optimal": "optimal (ours)",
    FILTERED: "TA-BVNS-A* (Filtered)",
}
#: What `max_steering_deg` measures in a row (D13).
STEERING_TURN = "max turn angle at a grid corner"
STEERING_WHEEL = "front wheel atan(L*kappa_max)"

ProgressFn = Callable[[int, int, str], None]


@dataclass
class MapRun:
    """One map's measurements: the scenario, each planner's reference plan (with its
    closed cells) and timings, and the filtered + smoothed TA-BVNS-A* path."""

    scenario: Scenario
    plans: dict[str, PlanResult]
    times_ms: dict[str, list[float]]
    wall_ms: dict[str, list[float]]
    smoothed: SmoothedPath


@dataclass
class PaperResults:
    """Everything :func:`measure_paper` measured: table rows, metadata, and per map
    size the plans the figures draw (see `offroad.figures.write_figures`)."""

    rows: list[dict[str, Any]]
    meta: dict[str, Any]
    maps: dict[int, MapRun] = field(default_factory=dict)


def _git_commit() -> str | None:
    try:
        here = Path(__file__).resolve().parent
        out = subprocess.run(
            ["git", "rev-parse", "HEAD"],
            cwd=here,
            capture_output=True,
            text=True,
            timeout=5,
            check=True,
        )
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=no"],
            cwd=here,
            capture_output=True,
            text=True,
            timeout=5,
            check=True,
        )
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout.strip() + ("-dirty" if dirty.stdout.strip() else "")


def _cpu_name() -> str:
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            for line in f:
                if line.lower().startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def run_metadata(
    seed: int, runs: int, sizes: Sequence[int], vehicle: Vehicle | None = None
) -> dict[str, Any]:
    """Seed, runs, sizes, git commit, host, CPU, versions and the UTC date of a run (habit 10)."""
    from offroad import __version__
    from offroad.config import Vehicle as _Vehicle

    v = _Vehicle() if vehicle is None else vehicle
    return {
        "seed": int(seed),
        "runs": int(runs),
        "sizes_m": [int(s) for s in sizes],
        "git_commit": _git_commit(),
        "host": platform.node(),
        "cpu": _cpu_name(),
        "cpu_count": os.cpu_count(),
        "platform": platform.platform(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "offroad": __version__,
        "date_utc": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
        "vehicle": {
            "width_m": v.width_m,
            "wheelbase_m": v.wheelbase_m,
            "max_steering_deg": v.max_steering_deg,
            "max_curvature_per_m": v.max_curvature_per_m,
        },
        "timing": "time_ms: the core's own search timer (+ filter + smooth for the filtered row); "
        "wall_ms: the Python call; layers are built once per map and timed separately",
    }


def _stats(xs: Sequence[float]) -> tuple[float, float]:
    a = np.asarray(xs, dtype=np.float64)
    return float(a.mean()), float(a.std(ddof=1)) if len(a) > 1 else 0.0


def path_row(
    size_m: int,
    planner: str,
    scenario: Scenario,
    result: PlanResult,
    optimal_J: float,
    vehicle: Vehicle,
    smoothed: SmoothedPath | None = None,
    times_ms: Sequence[float] = (),
    wall_ms: Sequence[float] = (),
) -> dict[str, Any]:
    """One table row: the metrics of `result` (or of `smoothed`, the filtered row) and
    its timing. Raw grid rows report the max turn angle as `max_steering_deg` (the
    paper's reading: 45° or 90°), smoothed rows atan(L·κ_max) (D13); `steering_measure`
    says which, `front_wheel_steering_deg` is atan(L·κ_max) for every row."""
    from offroad.metrics import evaluate

    t = scenario.terrain
    m = evaluate(t, result if smoothed is None else smoothed, vehicle=vehicle)
    mean, std = _stats(times_ms) if len(times_ms) else (math.nan, math.nan)
    if smoothed is None:
        feasible = bool(m.max_curvature <= vehicle.max_curvature_per_m)
        steering, measure, key_nodes = m.max_turn_deg, STEERING_TURN, len(result.cells)
    else:
        feasible = bool(smoothed.feasible)
        steering, measure, key_nodes = m.max_steering_deg, STEERING_WHEEL, len(smoothed.key_cells)
    return {
        "map_size_m": int(size_m),
        "planner": planner,
        "label": LABELS.get(planner, planner),
        "smoother": None if smoothed is None else smoothed.smoother,
        "runs": len(times_ms),
        "time_ms_mean": mean,
        "time_ms_std": std,
        "time_ms_min": float(min(times_ms)) if len(times_ms) else math.nan,
        "wall_ms_mean": float(np.mean(wall_ms)) if len(wall_ms) else math.nan,
        "layers_ms": float(t.build_time_ms),
        "search_nodes": int(result.search_nodes),
        "forward_nodes": int(result.forward_nodes),
        "backward_nodes": int(result.backward_nodes),
        "path_cells": len(result.cells),
        "key_nodes": int(key_nodes),
        "path_length_m": float(m.length_2d_m),
        "path_length_3d_m": float(m.length_3d_m),
        "max_slope_percent": float(m.max_slope_percent),
        "max_turn_deg": float(m.max_turn_deg),
        "max_steering_deg": float(steering),
        "steering_measure": measure,
        "front_wheel_steering_deg": float(m.max_steering_deg),
        "max_curvature": float(m.max_curvature),
        "terrain_cost": float(m.terrain_cost),
        "cost_j": float(m.cost_j),
        "optimality_gap": float(m.cost_j / optimal_J - 1.0),
        "risk": float(m.risk),
        "min_clearance_m": float(m.min_clearance_m),
        "feasible": feasible,
        "violations": None if smoothed is None else len(smoothed.violations),
    }


def _same_plan(ref: PlanResult, r: PlanResult) -> None:
    if (
        r.search_nodes != ref.search_nodes
        or not np.array_equal(r.cells, ref.cells)
        or r.cost_j != ref.cost_j
    ):
        raise InternalError(
            f"{ref.planner} is not deterministic: {ref.search_nodes} vs {r.search_nodes} nodes"
        )


def _measure_map(
    size_m: int, seed: int, runs: int, vehicle: Vehicle, tick: Callable[[str], None]
) -> tuple[MapRun, list[dict[str, Any]]]:
    from offroad import scenarios
    from offroad.planning import PLANNERS, plan
    from offroad.smoothing import smooth

    sc = scenarios.paper(size_m, seed=seed)
    t, a, b = sc.terrain, sc.start, sc.goal
    plans: dict[str, PlanResult] = {}
    times: dict[str, list[float]] = {}
    wall: dict[str, list[float]] = {}
    for planner in (*PLANNERS, FILTERED):
        name = "ta-bvns" if planner == FILTERED else planner
        # The reference run (closed cells recorded for the figures) also warms the caches.
        ref = plans[name] if name in plans else plan(t, a, b, planner=name, vehicle=vehicle)
        plans.setdefault(name, ref)
        if planner == FILTERED:
            ref_sp = smooth(t, ref, vehicle=vehicle, smoother="bezier")
        times[planner], wall[planner] = [], []
        for _ in range(runs):
            t0 = time.perf_counter()
            r = plan(t, a, b, planner=name, vehicle=vehicle, record_closed=False)
            ms = r.search_time_ms
            if planner == FILTERED:
                sp = smooth(t, r, vehicle=vehicle, smoother="bezier")
                if not np.array_equal(sp.key_cells, ref_sp.key_cells) or len(sp.s) != len(ref_sp.s):
                    raise InternalError("smoothing is not deterministic")
                ms += sp.filter_time_ms + sp.smooth_time_ms
            wall[planner].append((time.perf_counter() - t0) * 1e3)
            times[planner].append(ms)
            _same_plan(ref, r)
            tick(f"{size_m} m {planner}")
    from offroad.metrics import evaluate

    opt_j = evaluate(t, plans["optimal"], vehicle=vehicle).cost_j
    rows = [
        path_row(
            size_m,
            p,
            sc,
            plans["ta-bvns" if p == FILTERED else p],
            opt_j,
            vehicle,
            smoothed=ref_sp if p == FILTERED else None,
            times_ms=times[p],
            wall_ms=wall[p],
        )
        for p in (*PLANNERS, FILTERED)
    ]
    return MapRun(sc, plans, times, wall, ref_sp), rows


def measure_paper(
    runs: int = 30,
    sizes: Sequence[int] = (50, 100, 200),
    seed: int = 0,
    progress: ProgressFn | None = None,
    vehicle: Vehicle | None = None,
) -> PaperResults:
    """Measures every planner on every paper map (D14, D15); `progress(done, total,
    label)` is called after each timed run."""
    from offroad.config import Vehicle as _Vehicle
    from offroad.planning import PLANNERS

    if runs < 1:
        raise InvalidParameterError(f"runs must be >= 1, got {runs}")
    if not sizes:
        raise InvalidParameterError("sizes must name at least one map size")
    v = _Vehicle() if vehicle is None else vehicle
    total = runs * (len(PLANNERS) + 1) * len(sizes)
    done = 0

    def tick(label: str) -> None:
        nonlocal done
        done += 1
        if progress is not None:
            progress(done, total, label)

    out = PaperResults(rows=[], meta=run_metadata(seed, runs, sizes, v))
    for size in sizes:
        m, rows = _measure_map(int(size), seed, runs, v, tick)
        out.maps[int(size)] = m
        out.rows.extend(rows)
    return out


def run_paper(
    runs: int = 30,
    sizes: Sequence[int] = (50, 100, 200),
    seed: int = 0,
    progress: ProgressFn | None = None,
) -> list[dict[str, Any]]:
    """The table rows of :func:`measure_paper`: one per map and planner, plus the
    filtered TA-BVNS-A* row (search + filter + smooth, as Table 4)."""
    return measure_paper(runs=runs, sizes=sizes, seed=seed, progress=progress).rows


def _json_value(v: Any) -> Any:
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return v


def paper_document(rows: Sequence[dict[str, Any]], meta: dict[str, Any]) -> dict[str, Any]:
    """The versioned `offroad paper --json` document (schema `paper.schema.json`);
    non-finite numbers (an unbounded curvature at a corner) become null."""
    from offroad.routes import SCHEMA_VERSION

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
    from offroad import _atomic

    target = Path(path)
    fig = Path(figures_dir) if figures_dir is not None else target.parent
    rel = os.path.relpath(fig, target.parent)
    prefix = "" if rel == "." else rel.replace(os.sep, "/") + "/"
    return _atomic.write_text(target, results_markdown(rows, meta, prefix))


# --- Tables (built from rows; no measuring below this line) -------------------------------

#: The published values of Tables 2-4 (Zhang et al., Sec. 7): per (map size, planner),
#: time mean and std (ms), max path slope (%), max steering angle (deg), search nodes,
#: path length (m). None where the paper does not report the value.
PUBLISHED: dict[tuple[int, str], tuple[float, float, float | None, float, int, float]] = {
    (50, "astar-3d"): (6.88, 0.79, 26.72, 45.00, 1764, 72.53),
    (50, "ta-astar"): (6.57, 0.26, 22.64, 45.00, 739, 71.36),
    (50, "ta-bvns"): (1.88, 0.59, None, 90.00, 203, 72.06),
    (50, FILTERED): (8.24, 0.32, None, 33.68, 203, 73.35),
    (100, "astar-3d"): (25.67, 1.80, 42.35, 45.00, 6918, 157.15),
    (100, "ta-astar"): (18.43, 0.86, 39.90, 90.00, 4159, 165.54),
    (100, "ta-bvns"): (11.11, 0.41, None, 90.00, 687, 172.18),
    (100, FILTERED): (13.05, 1.53, None, 31.36, 687, 162.02),
    (200, "astar-3d"): (139.89, 5.76, 42.51, 45.00, 29180, 260.84),
    (200, "ta-astar"): (187.86, 8.80, 38.81, 90.00, 14453, 281.56),
    (200, "ta-bvns"): (70.38, 5.66, None, 90.00, 1709, 298.20),
    (200, FILTERED): (73.46, 3.88, None, 32.60, 1709, 269.33),
}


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
    return ", ".join(
        f"{size} m: {_change(PUBLISHED[(size, a)][idx], PUBLISHED[(size, b)][idx])}"
        for size in (50, 100, 200)
    )


def _per_map(
    rows: Sequence[dict[str, Any]], planner: str, fmt: Callable[[dict[str, Any]], str]
) -> str:
    return ", ".join(f"{r['map_size_m']} m: {fmt(r)}" for r in rows if r["planner"] == planner)


def _discussion(rows: Sequence[dict[str, Any]], wheelbase: float, kmax: float) -> list[str]:
    """The bullets of 'where we agree and where we differ', every number from `rows`."""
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
        "planners on each map (the 2-core machine was shared with other work while measuring, "
        "which inflates the std of the slower searches).",
    ]


def results_markdown(
    rows: Sequence[dict[str, Any]], meta: dict[str, Any], figure_prefix: str = ""
) -> str:
    """The text of `paper-results.md` (see :func:`write_results_markdown`)."""
    v = meta.get("vehicle", {})
    wheelbase = float(v.get("wheelbase_m", 2.8))
    kmax = float(v.get("max_curvature_per_m", 0.15))
    from offroad.figures import FIGURES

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
        "`offroad.scenarios.paper` (DESIGN D14): the paper does not publish its maps, so ours are "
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
        *_discussion(rows, wheelbase, kmax),
        "",
        "## Figures",
        "",
        *[f"- [{cap}]({figure_prefix}{name})" for name, cap in FIGURES],
        "",
        *[f"![{cap}]({figure_prefix}{name})" for name, cap in FIGURES],
        "",
    ]
    return "\n".join(lines)

"""The paper's experiments (Sec. 7) on our maps: plan, time, and record the run.

Measuring is separate from building tables (benchmark logs keep raw results
and the machine they came from; tables are built later from those):
:func:`measure_paper` plans every paper scenario (D14) with every planner, times
``runs`` repetitions (D15: mean ± std over 30 runs; nodes, paths and costs are
deterministic and are checked identical across the runs while they are timed)
and keeps the plans for the figures; :func:`run_paper` returns only its rows;
:func:`run_metadata` records seed, commit, host, CPU and load beside them.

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
from typing import Any

import numpy as np

from offroad import scenarios
from offroad._core import __version__
from offroad.config import Vehicle
from offroad.errors import InternalError, InvalidParameterError
from offroad.metrics import evaluate
from offroad.paper.published import FILTERED, LABELS
from offroad.planning import PLANNERS, PlannerName, PlanResult, plan
from offroad.scenarios import Scenario
from offroad.smoothing import SmoothedPath, smooth

__all__ = [
    "STEERING_TURN",
    "STEERING_WHEEL",
    "MapRun",
    "PaperResults",
    "ProgressFn",
    "load_average_1m",
    "measure_paper",
    "path_row",
    "run_metadata",
    "run_paper",
]

#: What `max_steering_deg` measures in a row (D13).
STEERING_TURN = "max turn angle at a grid corner"
STEERING_WHEEL = "front wheel atan(L*kappa_max)"

#: ``progress(done, total, label)``, called after each timed run.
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
    size the plans the figures draw (see :func:`offroad.paper.figures.write_figures`)."""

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


def load_average_1m() -> float | None:
    """The 1-minute load average of the machine (runnable processes, averaged), or
    ``None`` where the OS does not report one (Windows)."""
    try:
        return float(os.getloadavg()[0])
    except (AttributeError, OSError):
        return None


def run_metadata(
    seed: int, runs: int, sizes: Sequence[int], vehicle: Vehicle | None = None
) -> dict[str, Any]:
    """Seed, runs, sizes, git commit, host, CPU, the load average now
    (``load_avg_1m_start``), versions and the UTC date of a run."""
    v = Vehicle() if vehicle is None else vehicle
    return {
        "seed": int(seed),
        "runs": int(runs),
        "sizes_m": [int(s) for s in sizes],
        "git_commit": _git_commit(),
        "host": platform.node(),
        "cpu": _cpu_name(),
        "cpu_count": os.cpu_count(),
        "load_avg_1m_start": load_average_1m(),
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
    optimal_cost_j: float,
    vehicle: Vehicle,
    smoothed: SmoothedPath | None = None,
    times_ms: Sequence[float] = (),
    wall_ms: Sequence[float] = (),
) -> dict[str, Any]:
    """One table row: the metrics of `result` (or of `smoothed`, the filtered row) and
    its timing; `optimal_cost_j` is the exact optimum's J on the same map, the
    yardstick of `optimality_gap`. Raw grid rows report the max turn angle as
    `max_steering_deg` (the paper's reading: 45° or 90°), smoothed rows
    atan(L·κ_max) (D13); `steering_measure` says which, `front_wheel_steering_deg`
    is atan(L·κ_max) for every row."""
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
        "optimality_gap": float(m.cost_j / optimal_cost_j - 1.0),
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
    sc = scenarios.paper(size_m, seed=seed)
    t, a, b = sc.terrain, sc.start, sc.goal
    plans: dict[str, PlanResult] = {}
    times: dict[str, list[float]] = {}
    wall: dict[str, list[float]] = {}
    ref_sp: SmoothedPath | None = None
    # Each row's name and the planner it runs: the filtered row is TA-BVNS-A* + smoothing.
    jobs: list[tuple[str, PlannerName]] = [*((p, p) for p in PLANNERS), (FILTERED, "ta-bvns")]
    for planner, name in jobs:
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
            if ref_sp is not None and planner == FILTERED:
                sp = smooth(t, r, vehicle=vehicle, smoother="bezier")
                if not np.array_equal(sp.key_cells, ref_sp.key_cells) or len(sp.s) != len(ref_sp.s):
                    raise InternalError("smoothing is not deterministic")
                ms += sp.filter_time_ms + sp.smooth_time_ms
            wall[planner].append((time.perf_counter() - t0) * 1e3)
            times[planner].append(ms)
            _same_plan(ref, r)
            tick(f"{size_m} m {planner}")
    if ref_sp is None:  # FILTERED is the last planner of the loop, so it ran
        raise InternalError("the filtered row was not measured")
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
    label)` is called after each timed run. The metadata records the load average
    before (``load_avg_1m_start``) and after (``load_avg_1m_end``) measuring."""
    if runs < 1:
        raise InvalidParameterError(f"runs must be >= 1, got {runs}")
    if not sizes:
        raise InvalidParameterError("sizes must name at least one map size")
    v = Vehicle() if vehicle is None else vehicle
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
    out.meta["load_avg_1m_end"] = load_average_1m()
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

"""The paper's experiments (Sec. 7) on many maps: plan, time, and record the run.

Measuring is separate from building tables (benchmark logs keep raw results
and the machine they came from; tables are built later from those):
:func:`measure_paper` plans the paper scenario (D14) of every size for ``maps``
seeds with every planner, the filtered TA-BVNS-A* and the ablations of
TA-BVNS-A* (:data:`ABLATIONS`: each mechanism switched off on its own, then all
three). The first seed's map is the paper's protocol: ``runs`` timed
repetitions (D15: mean ± std over 30 runs) and the plans kept for the figures;
every other map is timed ``map_runs`` times (:func:`default_map_runs`). Nodes,
paths and costs are deterministic and are checked identical across the runs
while they are timed. :func:`run_paper` returns only the first seed's rows;
:func:`run_metadata` records seeds, runs, commit, host, CPU and load.

>>> from offroad import paper
>>> res = paper.measure_paper(maps=2, runs=2, map_runs=1, sizes=(50,))
>>> sorted({r["seed"] for r in res.map_rows}), [r["planner"] for r in res.rows][5]
([0, 1], 'ta-bvns (filtered)')
>>> next(r for r in res.rows if r["planner"] == "optimal")["optimality_gap"]
0.0
"""

from __future__ import annotations

import datetime
import math
import os
import platform
import subprocess
import time
from collections.abc import Callable, Mapping, Sequence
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
    "ABLATIONS",
    "ALL_OFF",
    "MECHANISMS",
    "ROWS",
    "STEERING_TURN",
    "STEERING_WHEEL",
    "TABLE_ROWS",
    "MapRun",
    "MapRuns",
    "PaperResults",
    "ProgressFn",
    "default_map_runs",
    "label",
    "load_average_1m",
    "map_runs_for",
    "measure_paper",
    "path_row",
    "run_metadata",
    "run_paper",
]

#: What `max_steering_deg` measures in a row (D13).
STEERING_TURN = "max turn angle at a grid corner"
STEERING_WHEEL = "front wheel atan(L*kappa_max)"

#: The three mechanisms of TA-BVNS-A* (D7, D9, D10), as `PlanOptions` fields.
MECHANISMS: tuple[str, ...] = ("bidirectional", "variable_neighbourhood", "exponential_weighting")

#: The row of TA-BVNS-A* with all three mechanisms off: the search of TA-A*.
ALL_OFF = "ta-bvns w/o all three"

#: The ablation rows: TA-BVNS-A* (`planner="ta-bvns"`) with these `PlanOptions`
#: overrides, each mechanism switched off on its own, then all three.
ABLATIONS: dict[str, dict[str, bool]] = {
    "ta-bvns w/o bidirectional": {"bidirectional": False},
    "ta-bvns w/o variable neighbourhood": {"variable_neighbourhood": False},
    "ta-bvns w/o exponential weighting": {"exponential_weighting": False},
    ALL_OFF: dict.fromkeys(MECHANISMS, False),
}

#: The rows of Tables 2-4: every planner, then the filtered TA-BVNS-A*.
TABLE_ROWS: tuple[str, ...] = (*PLANNERS, FILTERED)
#: Every row measured on each map, in this order.
ROWS: tuple[str, ...] = (*TABLE_ROWS, *ABLATIONS)

_ABLATION_LABELS = {
    "ta-bvns w/o bidirectional": "TA-BVNS-A* without bidirectional search",
    "ta-bvns w/o variable neighbourhood": "TA-BVNS-A* without variable neighbourhood",
    "ta-bvns w/o exponential weighting": "TA-BVNS-A* without exponential weighting",
    ALL_OFF: "TA-BVNS-A* without all three (= TA-A*)",
}

#: ``progress(done, total, label)``, called after each timed run.
ProgressFn = Callable[[int, int, str], None]

#: Timed runs per map: one count for every size, or a count per map size (metres).
MapRuns = int | Mapping[int, int]


def label(row: str) -> str:
    """The display name of a row: the paper's name of a planner, or the ablation's."""
    return LABELS.get(row) or _ABLATION_LABELS.get(row, row)


def default_map_runs(size_m: int) -> int:
    """Timed runs on each map but the first: 3 at every size.

    A map's time is the median of its runs (taken round the rows, so a change of
    load touches them alike), and the tables report the median of it over the
    maps. Measured on 2 cores shared with other work (load 1.2-2.9), two complete
    runs of 30 maps per size: with 1 run per map the per-size medians of the time
    moved by 33 % (50 m), 36 % (100 m) and 8 % (200 m) on average between the two,
    and the six time claims' counts by 4, 8 and 7 maps in all; with 3 runs by 22 %,
    11 % and 6 %, and 5, 2 and 3 maps; 5 runs did no better (7 %, 7 %, 11 %; 3, 6,
    2 maps), the load of the machine dominating. The 90 maps take about 13 s to
    measure with 3 runs (10 s with 1), most of it building the maps.

    >>> [default_map_runs(s) for s in (50, 100, 200)]
    [3, 3, 3]
    """
    if size_m < 1:
        raise InvalidParameterError(f"size_m must be >= 1, got {size_m}")
    return 3


def map_runs_for(map_runs: MapRuns | None, size_m: int) -> int:
    """The timed runs per map of `size_m` under `map_runs` (None: :func:`default_map_runs`)."""
    if map_runs is None:
        n = default_map_runs(size_m)
    elif isinstance(map_runs, Mapping):
        if size_m not in map_runs:
            raise InvalidParameterError(
                f"map_runs names no runs for the {size_m} m maps "
                f"(it has {', '.join(f'{s} m' for s in sorted(map_runs))})"
            )
        n = map_runs[size_m]
    else:
        n = map_runs
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise InvalidParameterError(f"map_runs must be >= 1 per map, got {n!r} for {size_m} m")
    return n


@dataclass
class MapRun:
    """One map's measurements: the scenario, each row's reference plan (with its
    closed cells; the filtered row shares TA-BVNS-A*'s) and timings, and the
    filtered + smoothed TA-BVNS-A* path."""

    scenario: Scenario
    plans: dict[str, PlanResult]
    times_ms: dict[str, list[float]]
    wall_ms: dict[str, list[float]]
    smoothed: SmoothedPath


@dataclass
class PaperResults:
    """Everything :func:`measure_paper` measured: the first seed's rows (`rows`, the
    paper's protocol), every map's rows (`map_rows`, the first seed's included),
    metadata, and per map size the first seed's plans the figures draw (see
    :func:`offroad.paper.figures.write_figures`)."""

    rows: list[dict[str, Any]]
    meta: dict[str, Any]
    maps: dict[int, MapRun] = field(default_factory=dict)
    map_rows: list[dict[str, Any]] = field(default_factory=list)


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
    seed: int,
    runs: int,
    sizes: Sequence[int],
    vehicle: Vehicle | None = None,
    maps: int = 1,
    map_runs: MapRuns | None = None,
) -> dict[str, Any]:
    """Seeds, runs, sizes, git commit, host, CPU, the load average now
    (``load_avg_1m_start``), versions and the UTC date of a run. `seed` is the
    first seed; the maps of each size are seeds ``seed .. seed + maps - 1``."""
    v = Vehicle() if vehicle is None else vehicle
    return {
        "seed": int(seed),
        "runs": int(runs),
        "sizes_m": [int(s) for s in sizes],
        "maps": int(maps),
        "seeds": list(range(int(seed), int(seed) + int(maps))),
        "map_runs": {str(int(s)): map_runs_for(map_runs, int(s)) for s in sizes},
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
        "wall_ms: the Python call; layers are built once per map and timed separately; "
        "time_ms_median is a map's time in the distributions",
    }


def _stats(xs: Sequence[float]) -> tuple[float, float]:
    a = np.asarray(xs, dtype=np.float64)
    return float(a.mean()), float(a.std(ddof=1)) if len(a) > 1 else 0.0


def _mechanisms(result: PlanResult) -> dict[str, bool | None]:
    """Which TA-BVNS-A* mechanisms the search of `result` used: TA-A* none of them,
    TA-BVNS-A* those its options switch on, the other planners None (not theirs)."""
    if result.planner == "ta-astar":
        return dict.fromkeys(MECHANISMS, False)
    if result.planner == "ta-bvns" and result.options is not None:
        return {m: bool(getattr(result.options, m)) for m in MECHANISMS}
    return dict.fromkeys(MECHANISMS, None)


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
    its timing; `planner` names the row (a planner, the filtered row or an
    ablation), `optimal_cost_j` is the exact optimum's J on the same map, the
    yardstick of `optimality_gap`. Raw grid rows report the max turn angle as
    `max_steering_deg` (the paper's reading: 45° or 90°), smoothed rows
    atan(L·κ_max) (D13); `steering_measure` says which, `front_wheel_steering_deg`
    is atan(L·κ_max) for every row. `time_ms_median` is the median of `times_ms`."""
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
        "seed": int(scenario.seed),
        "planner": planner,
        "label": label(planner),
        "base_planner": result.planner,
        **_mechanisms(result),
        "smoother": None if smoothed is None else smoothed.smoother,
        "runs": len(times_ms),
        "time_ms_mean": mean,
        "time_ms_std": std,
        "time_ms_min": float(min(times_ms)) if len(times_ms) else math.nan,
        "time_ms_median": float(np.median(times_ms)) if len(times_ms) else math.nan,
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


@dataclass(frozen=True)
class _Job:
    """One row of a map: `planner` with the `PlanOptions` `overrides`, smoothed or not."""

    row: str
    planner: PlannerName
    overrides: dict[str, Any]
    smoothed: bool = False


_JOBS: tuple[_Job, ...] = (
    *(_Job(p, p, {}) for p in PLANNERS),
    _Job(FILTERED, "ta-bvns", {}, smoothed=True),
    *(_Job(name, "ta-bvns", o) for name, o in ABLATIONS.items()),
)


def _measure_map(
    size_m: int,
    seed: int,
    runs: int,
    vehicle: Vehicle,
    tick: Callable[[str], None],
    record_closed: bool,
) -> tuple[MapRun, list[dict[str, Any]]]:
    sc = scenarios.paper(size_m, seed=seed)
    t, a, b = sc.terrain, sc.start, sc.goal
    plans: dict[str, PlanResult] = {}
    times: dict[str, list[float]] = {}
    wall: dict[str, list[float]] = {}
    ref_sp: SmoothedPath | None = None
    for job in _JOBS:
        # The filtered row smooths TA-BVNS-A*'s path: the same search, timed again with
        # filter + smooth. Every other row's reference run (closed cells recorded for the
        # figures on the first seed) also warms the caches.
        key = "ta-bvns" if job.smoothed else job.row
        if key not in plans:
            plans[key] = plan(
                t,
                a,
                b,
                planner=job.planner,
                vehicle=vehicle,
                record_closed=record_closed,
                **job.overrides,
            )
        if job.smoothed:
            ref_sp = smooth(t, plans[key], vehicle=vehicle, smoother="bezier")
        times[job.row], wall[job.row] = [], []
    # The timed runs go round the rows, so that a change in the machine's load during
    # the map's runs touches every row alike and the rows of one map stay comparable.
    for _ in range(runs):
        for job in _JOBS:
            ref = plans["ta-bvns" if job.smoothed else job.row]
            t0 = time.perf_counter()
            r = plan(
                t, a, b, planner=job.planner, vehicle=vehicle, record_closed=False, **job.overrides
            )
            ms = r.search_time_ms
            if ref_sp is not None and job.smoothed:
                sp = smooth(t, r, vehicle=vehicle, smoother="bezier")
                if not np.array_equal(sp.key_cells, ref_sp.key_cells) or len(sp.s) != len(ref_sp.s):
                    raise InternalError("smoothing is not deterministic")
                ms += sp.filter_time_ms + sp.smooth_time_ms
            wall[job.row].append((time.perf_counter() - t0) * 1e3)
            times[job.row].append(ms)
            _same_plan(ref, r)
            tick(f"{size_m} m seed {seed} {job.row}")
    if ref_sp is None:  # the filtered job is one of _JOBS, so it ran
        raise InternalError("the filtered row was not measured")
    opt_j = evaluate(t, plans["optimal"], vehicle=vehicle).cost_j
    rows = [
        path_row(
            size_m,
            job.row,
            sc,
            plans["ta-bvns" if job.smoothed else job.row],
            opt_j,
            vehicle,
            smoothed=ref_sp if job.smoothed else None,
            times_ms=times[job.row],
            wall_ms=wall[job.row],
        )
        for job in _JOBS
    ]
    return MapRun(sc, plans, times, wall, ref_sp), rows


def measure_paper(
    runs: int = 30,
    sizes: Sequence[int] = (50, 100, 200),
    seed: int = 0,
    progress: ProgressFn | None = None,
    vehicle: Vehicle | None = None,
    *,
    maps: int = 30,
    map_runs: MapRuns | None = None,
) -> PaperResults:
    """Measures every row of :data:`ROWS` on `maps` paper maps of each size (seeds
    `seed` .. `seed + maps - 1`, D14, D15): `runs` timed runs on the first seed's map,
    `map_runs` (:func:`map_runs_for`) on every other. `progress(done, total,
    label)` is called after each timed run. The metadata records the load average
    before (``load_avg_1m_start``) and after (``load_avg_1m_end``) measuring."""
    if isinstance(runs, bool) or not isinstance(runs, int) or runs < 1:
        raise InvalidParameterError(f"runs must be >= 1, got {runs}")
    if isinstance(maps, bool) or not isinstance(maps, int) or maps < 1:
        raise InvalidParameterError(f"maps must be >= 1, got {maps}")
    if not sizes:
        raise InvalidParameterError("sizes must name at least one map size")
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise InvalidParameterError(f"seed must be a non-negative integer, got {seed!r}")
    per_map = {int(s): map_runs_for(map_runs, int(s)) for s in sizes}
    v = Vehicle() if vehicle is None else vehicle
    total = len(_JOBS) * sum(runs + (maps - 1) * per_map[int(s)] for s in sizes)
    done = 0

    def tick(label: str) -> None:
        nonlocal done
        done += 1
        if progress is not None:
            progress(done, total, label)

    out = PaperResults(rows=[], meta=run_metadata(seed, runs, sizes, v, maps, map_runs))
    for size in sizes:
        for s in range(seed, seed + maps):
            first = s == seed
            n = runs if first else per_map[int(size)]
            m, rows = _measure_map(int(size), s, n, v, tick, record_closed=first)
            if first:
                out.maps[int(size)] = m
                out.rows.extend(rows)
            out.map_rows.extend(rows)
    out.meta["load_avg_1m_end"] = load_average_1m()
    return out


def run_paper(
    runs: int = 30,
    sizes: Sequence[int] = (50, 100, 200),
    seed: int = 0,
    progress: ProgressFn | None = None,
    *,
    maps: int = 1,
) -> list[dict[str, Any]]:
    """The first seed's rows of :func:`measure_paper` (one map per size by default):
    one per planner, the filtered TA-BVNS-A* row (search + filter + smooth, as
    Table 4) and the ablation rows."""
    return measure_paper(runs=runs, sizes=sizes, seed=seed, progress=progress, maps=maps).rows

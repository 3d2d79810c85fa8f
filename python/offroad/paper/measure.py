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
while they are timed. :func:`run_paper` returns only the first seed's rows.
The rows and their metrics are :mod:`offroad.paper.rows`; the timing protocol and
the run's metadata (seeds, runs, commit, host, CPU and load) are
:mod:`offroad.paper.meta`. Their names are re-exported here.

>>> from offroad import paper
>>> res = paper.measure_paper(maps=2, runs=2, map_runs=1, sizes=(50,))
>>> sorted({r["seed"] for r in res.map_rows}), [r["planner"] for r in res.rows][5]
([0, 1], 'ta-bvns (filtered)')
>>> next(r for r in res.rows if r["planner"] == "optimal")["optimality_gap"]
0.0
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from offroad import scenarios
from offroad.config import Vehicle
from offroad.errors import InternalError, InvalidParameterError
from offroad.metrics import evaluate
from offroad.paper.meta import (
    MapRuns,
    default_map_runs,
    load_average_1m,
    map_runs_for,
    run_metadata,
)
from offroad.paper.published import FILTERED
from offroad.paper.rows import (
    ABLATIONS,
    ALL_OFF,
    MECHANISMS,
    ROWS,
    STEERING_TURN,
    STEERING_WHEEL,
    TABLE_ROWS,
    label,
    path_row,
)
from offroad.planning import PAPER_PLANNERS, PlannerName, PlanResult, plan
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

#: ``progress(done, total, label)``, called after each timed run.
ProgressFn = Callable[[int, int, str], None]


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
    *(_Job(p, p, {}) for p in PAPER_PLANNERS),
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

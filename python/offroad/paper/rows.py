"""The rows measured on each paper map, and one row's metrics.

Every map gets one row per planner, the filtered TA-BVNS-A* (search + filter +
smooth, as Table 4) and the ablations of TA-BVNS-A* (:data:`ABLATIONS`: each
mechanism switched off on its own, then all three). :func:`path_row` turns a
plan (or a smoothed path) and its timed runs into the row the tables read.

>>> ROWS[5], len(ROWS), label(ALL_OFF)
('ta-bvns (filtered)', 10, 'TA-BVNS-A* without all three (= TA-A*)')
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from offroad.config import Vehicle
from offroad.metrics import evaluate
from offroad.paper.published import FILTERED, LABELS
from offroad.planning import PAPER_PLANNERS, PlanResult
from offroad.scenarios import Scenario
from offroad.smoothing import SmoothedPath

__all__ = [
    "ABLATIONS",
    "ALL_OFF",
    "MECHANISMS",
    "ROWS",
    "STEERING_TURN",
    "STEERING_WHEEL",
    "TABLE_ROWS",
    "label",
    "path_row",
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
TABLE_ROWS: tuple[str, ...] = (*PAPER_PLANNERS, FILTERED)
#: Every row measured on each map, in this order.
ROWS: tuple[str, ...] = (*TABLE_ROWS, *ABLATIONS)

_ABLATION_LABELS = {
    "ta-bvns w/o bidirectional": "TA-BVNS-A* without bidirectional search",
    "ta-bvns w/o variable neighbourhood": "TA-BVNS-A* without variable neighbourhood",
    "ta-bvns w/o exponential weighting": "TA-BVNS-A* without exponential weighting",
    ALL_OFF: "TA-BVNS-A* without all three (= TA-A*)",
}


def label(row: str) -> str:
    """The display name of a row: the paper's name of a planner, or the ablation's."""
    return LABELS.get(row) or _ABLATION_LABELS.get(row, row)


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

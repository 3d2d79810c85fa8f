"""`offroad demo`: the built-in default scenario (the paper's 200 m map), end to end.

Every planner on the same map, TA-BVNS-A* and the exact optimum filtered and
smoothed with both smoothers, a table of the honest metrics (D13) and the figures: the terrain
layers (`offroad.plot.write_layer_figures`) and one route figure per row
(`offroad.plot.write_route_figure`). The command line is `offroad.cli.demo`.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from offroad import scenarios
from offroad.config import Vehicle
from offroad.metrics import evaluate
from offroad.paper.measure import path_row
from offroad.planning import PLANNERS, PlanResult, plan
from offroad.plot import write_layer_figures, write_route_figure
from offroad.smoothing import SMOOTHERS, SmoothedPath, smooth


def _num(fmt: str) -> Callable[[Any], str]:
    def f(v: Any) -> str:
        if isinstance(v, bool):
            return "yes" if v else "no"
        if isinstance(v, float) and not math.isfinite(v):
            return "inf"
        return format(v, fmt)

    return f


#: The columns of the demo table: header, row key, width, formatter.
COLUMNS: tuple[tuple[str, str, int, Callable[[Any], str]], ...] = (
    ("planner", "planner", 18, str),
    ("nodes", "search_nodes", 7, _num(",")),
    ("time ms", "time_ms_mean", 8, _num(".2f")),
    ("length m", "path_length_m", 9, _num(".2f")),
    ("J", "cost_j", 9, _num(".1f")),
    ("gap", "optimality_gap", 8, _num("+.1%")),
    ("slope %", "max_slope_percent", 8, _num(".2f")),
    ("steer deg", "max_steering_deg", 9, _num(".1f")),
    ("feasible", "feasible", 8, _num("")),
)


def format_table(rows: Sequence[dict[str, Any]]) -> list[str]:
    """The demo table as text lines: planner, nodes, time, length, J, gap to the
    optimum, max slope, steering and feasibility of each row."""

    def line(cells: Sequence[str]) -> str:
        return " ".join(
            c.ljust(w) if i == 0 else c.rjust(w)
            for i, (c, (_, _, w, _)) in enumerate(zip(cells, COLUMNS, strict=True))
        )

    head = line([h for h, _, _, _ in COLUMNS])
    return [head, "-" * len(head), *(line([f(r[k]) for _, k, _, f in COLUMNS]) for r in rows)]


def run_demo(
    out_dir: str | os.PathLike[str],
    size_m: int = 200,
    seed: int = 0,
    out: Callable[[str], None] = print,
) -> int:
    """Plans the paper scenario of `size_m` with every planner, smooths TA-BVNS-A*
    with both smoothers, prints the table through `out` and writes the layer and
    route figures to `out_dir`. Returns the exit status (0)."""
    target = Path(out_dir)
    sc = scenarios.paper(size_m, seed=seed)
    terrain = sc.terrain
    vehicle = Vehicle()
    target.mkdir(parents=True, exist_ok=True)
    r, c = terrain.shape
    out(f"scenario {sc.name}: {r} x {c} cells, start {sc.start}, goal {sc.goal}")
    out(f"layers built in {terrain.build_time_ms:.1f} ms")
    fr = scenarios.layer_fractions(terrain)
    out("  " + ", ".join(f"{k} {v:.1%}" for k, v in fr.items() if v > 0))
    plans = {p: plan(terrain, sc.start, sc.goal, planner=p, vehicle=vehicle) for p in PLANNERS}
    opt_j = evaluate(terrain, plans["optimal"], vehicle=vehicle).cost_j
    rows: list[dict[str, Any]] = []
    routes: list[tuple[str, PlanResult, SmoothedPath | None]] = []
    for p, res in plans.items():
        rows.append(path_row(size_m, p, sc, res, opt_j, vehicle, times_ms=[res.search_time_ms]))
        routes.append((f"route_{p}.png", res, None))
    # The paper's pipeline (TA-BVNS-A* + filtering + smoothing), and the exact optimum smoothed.
    for p in ("ta-bvns", "optimal"):
        for s in SMOOTHERS:
            sp = smooth(terrain, plans[p], vehicle=vehicle, smoother=s)
            ms = plans[p].search_time_ms + sp.filter_time_ms + sp.smooth_time_ms
            row = path_row(size_m, p, sc, plans[p], opt_j, vehicle, smoothed=sp, times_ms=[ms])
            row["planner"] = f"{p} + {s}"
            rows.append(row)
            routes.append((f"route_{p}_{s}.png", plans[p], sp))
    out("")
    for line in format_table(rows):
        out(line)
    out(
        "time: one search (+ filter + smooth); gap: J / J_optimal - 1; steering: max grid turn "
        "for raw paths, atan(L*kappa_max) for smoothed ones"
    )
    out("")
    written = write_layer_figures(terrain, target)
    for name, res, route_sp in routes:
        written.append(write_route_figure(target / name, terrain, res, route_sp))
    for path in written:
        out(f"wrote {path}")
    return 0

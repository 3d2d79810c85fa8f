"""What smoothing costs the `optimal` path (issue #10 item 4, docs/smoothing.md).

For the paper maps of sizes 50, 100 and 200 m, seeds 0-9 (`offroad.scenarios.paper(size, seed)`),
plans `optimal`, smooths the grid path with both smoothers and compares the smoothed path's J
(`offroad.evaluate(terrain, smoothed).cost_j`, the exact crossed-cell integral) with the grid
path's J. Prints, per smoother and map size and over all maps, the distribution of the ratio
(min, quartiles, median, max), how many smoothed paths are feasible, and the run time of
filtering + smoothing (median and total over the maps; the only timed numbers). With
`--inflate` the planner inflates hazards by the vehicle's footprint (`inflate_by_vehicle=True`).
`--filter-ratio` / `--smooth-ratio` set `FilterParams.cost_ratio_max` and
`SmoothParams.cost_ratio_max` (the cost allowances).

    python benchmarks/smoothing_cost.py [--inflate] [--filter-ratio R] [--smooth-ratio R] [--seeds 10] [--json out.json]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from collections import defaultdict
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import offroad
from _common import metadata

SIZES = (50, 100, 200)


def measure(seeds: int, inflate: bool, filter_ratio: float, smooth_ratio: float) -> list[dict]:
    """One row per map and smoother."""
    rows = []
    fp = offroad.FilterParams(cost_ratio_max=filter_ratio)
    sp = offroad.SmoothParams(cost_ratio_max=smooth_ratio)
    for size in SIZES:
        for seed in range(seeds):
            sc = offroad.scenarios.paper(size, seed=seed)
            r = offroad.plan(sc.terrain, sc.start, sc.goal, "optimal", inflate_by_vehicle=inflate)
            grid_j = offroad.evaluate(sc.terrain, r).cost_j
            for smoother in offroad.SMOOTHERS:
                t0 = time.perf_counter()
                s = offroad.smooth(
                    sc.terrain, r, smoother=smoother, filter_params=fp, smooth_params=sp
                )
                ms = (time.perf_counter() - t0) * 1e3
                m = offroad.evaluate(sc.terrain, s)
                rows.append(
                    {
                        "size": size,
                        "seed": seed,
                        "smoother": smoother,
                        "grid_j": grid_j,
                        "smoothed_j": m.cost_j,
                        "ratio": m.cost_j / grid_j,
                        "feasible": bool(s.feasible),
                        "violations": sorted({v.kind for v in s.violations}),
                        "key_cells": len(s.key_cells),
                        "min_clearance_m": m.min_clearance_m,
                        "smooth_ms": ms,
                    }
                )
    return rows


def _dist(values: list[float]) -> str:
    q = np.quantile(values, [0.0, 0.25, 0.5, 0.75, 1.0])
    return " | ".join(f"{100 * (v - 1):+.1f} %" for v in q)


def table(rows: list[dict]) -> list[str]:
    out = [
        "| smoother | maps | min | q1 | median | q3 | max | feasible | smoothing median ms | total s |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    groups: dict[tuple[str, str], list[dict]] = defaultdict(list)
    for r in rows:
        groups[(r["smoother"], str(r["size"]))].append(r)
        groups[(r["smoother"], "all sizes")].append(r)
    for (smoother, size), rs in sorted(
        groups.items(), key=lambda kv: (kv[0][0], kv[0][1] == "all sizes", kv[0][1].zfill(4))
    ):
        ms = [r["smooth_ms"] for r in rs]
        feasible = sum(r["feasible"] for r in rs)
        out.append(
            f"| {smoother} | {size if size == 'all sizes' else size + ' m'} x {len(rs)} | "
            f"{_dist([r['ratio'] for r in rs])} | "
            f"{feasible}/{len(rs)} | {statistics.median(ms):.0f} | {sum(ms) / 1e3:.1f} |"
        )
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    ap.add_argument("--seeds", type=int, default=10, help="seeds per size (default 10)")
    ap.add_argument("--inflate", action="store_true", help="plan with inflate_by_vehicle=True")
    ap.add_argument("--filter-ratio", type=float, help="FilterParams.cost_ratio_max")
    ap.add_argument("--smooth-ratio", type=float, help="SmoothParams.cost_ratio_max")
    ap.add_argument("--json", help="write the raw rows and the run's metadata here")
    args = ap.parse_args()
    t0 = time.perf_counter()
    fr = offroad.FilterParams().cost_ratio_max if args.filter_ratio is None else args.filter_ratio
    sr = offroad.SmoothParams().cost_ratio_max if args.smooth_ratio is None else args.smooth_ratio
    rows = measure(args.seeds, args.inflate, fr, sr)
    wall = time.perf_counter() - t0
    print(
        f"optimal + smoothing on {len(SIZES)} sizes x {args.seeds} seeds, inflate_by_vehicle={args.inflate}, "
        f"cost_ratio_max: filter {fr}, smoothers {sr}: J(smoothed) / J(grid) - 1"
    )
    print("\n".join(table(rows)))
    load = os.getloadavg()
    print(
        f"wall {wall:.1f} s (planning included); load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}"
    )
    bad = [r for r in rows if not r["feasible"]]
    for r in bad:
        print(
            f"infeasible: {r['smoother']} {r['size']} m seed {r['seed']}: {', '.join(r['violations'])}"
        )
    worst = max(rows, key=lambda r: r["ratio"])
    print(
        f"worst: {worst['smoother']} {worst['size']} m seed {worst['seed']}: {100 * (worst['ratio'] - 1):+.2f} %"
    )
    if args.json:
        meta = metadata(seed=0, quick=False)
        with open(args.json, "w", encoding="utf-8") as f:
            json.dump(
                {"meta": meta, "args": vars(args), "wall_s": wall, "load": load, "rows": rows},
                f,
                indent=1,
            )


if __name__ == "__main__":
    main()

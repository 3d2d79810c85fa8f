"""Single-query rows of issue #11 item 5: `bounded` (suboptimality 0.05) against
`optimal`, side by side in one run, no Router, every cost included.

Maps: the realistic seeded DEM of bench_router.py (`layers_reference.make_dem`:
smooth hills, steep cones, rough patches, obstacles, the Table 1 surfaces; 4096²
by default) and the paper maps (50, 100, 200 m). Per map, 20 random far-apart
queries (both ends passable, at least half the map's diagonal apart, connected):
each is answered by today's baseline `offroad.plan(..., "optimal",
parallel=False)` (the one-thread search, the default before the two-thread one),
by the default `optimal` (two threads on large maps) and by `offroad.plan(...,
"bounded")` (wall time of the whole call: the heuristic's preparation and the
result's costs included); the true gap J_bounded / J_optimal - 1 must be at most
the suboptimality (the script stops otherwise). The strength of the single-query
bound, h(start)/J*, is the `lower_bound` of a paper planner (`ta-bvns`, which is
also timed: its J / J*). Prints the medians and ratios and writes the raw rows to
benchmarks/results/bounded-<n>.json.

    python3 benchmarks/bench_bounded.py                 # 4096² + paper maps
    python3 benchmarks/bench_bounded.py --size 1024 --queries 10

Not run in CI. Run it on a quiet machine (`uptime`); the load is recorded.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import offroad
from _common import RESULTS_DIR, git_commit
from bench_router import SEED, realistic


def timed(terrain, s, g, planner, **kw):
    t = time.perf_counter()
    r = offroad.plan(terrain, s, g, planner, record_closed=False, **kw)
    return r, time.perf_counter() - t


def far_pairs(terrain: offroad.Terrain, k: int, rng):
    """Yields far-apart pairs of passable cells (at least half the diagonal apart)."""
    rows, cols = terrain.shape
    free = np.argwhere(~terrain.impassable)
    diag = float(np.hypot(rows, cols))
    while True:
        a, b = free[rng.integers(0, len(free), 2)]
        if np.hypot(*(a - b)) >= 0.5 * diag:
            yield tuple(map(int, a)), tuple(map(int, b))


def run_map(name: str, terrain: offroad.Terrain, queries: int, eps: float) -> dict:
    rng = np.random.default_rng(SEED)
    rows = []
    for s, g in far_pairs(terrain, queries, rng):
        if len(rows) == queries:
            break
        try:
            best, t_opt = timed(terrain, s, g, "optimal", parallel=False)
        except offroad.NoPathError:
            continue
        two, t_two = timed(terrain, s, g, "optimal")
        if abs(two.cost_j - best.cost_j) > 1e-9 * best.cost_j:
            raise SystemExit(f"{name} {s}->{g}: two-thread J {two.cost_j} != {best.cost_j}")
        got, t_b = timed(terrain, s, g, "bounded", suboptimality=eps)
        fast, t_ta = timed(terrain, s, g, "ta-bvns")
        gap = got.cost_j / best.cost_j - 1
        if gap > eps + 1e-12 or got.gap_bound > eps + 1e-12:
            raise SystemExit(f"{name} {s}->{g}: true gap {gap}, proven {got.gap_bound} > {eps}")
        rows.append(
            {
                "start": s,
                "goal": g,
                "J": best.cost_j,
                "h_start_over_J": fast.lower_bound / best.cost_j,
                "optimal_s": t_opt,
                "optimal_two_threads_s": t_two,
                "bounded_s": t_b,
                "ta_bvns_s": t_ta,
                "optimal_nodes": best.search_nodes,
                "bounded_nodes": got.search_nodes,
                "true_gap": gap,
                "proven_gap": got.gap_bound,
                "ta_bvns_gap": fast.cost_j / best.cost_j - 1,
            }
        )
        print(
            f"  {s}->{g}: optimal {t_opt * 1e3:8.1f} ms {best.search_nodes:>9} | "
            f"bounded {t_b * 1e3:8.1f} ms {got.search_nodes:>9} gap {gap:.4f} "
            f"(proven {got.gap_bound:.4f}) | h/J* {rows[-1]['h_start_over_J']:.3f}",
            flush=True,
        )
    med = statistics.median
    ratios = [r["optimal_s"] / r["bounded_s"] for r in rows]
    summary = {
        "map": name,
        "cells": terrain.shape[0] * terrain.shape[1],
        "suboptimality": eps,
        "queries": len(rows),
        "optimal_ms_median": med(r["optimal_s"] for r in rows) * 1e3,
        "optimal_two_threads_ms_median": med(r["optimal_two_threads_s"] for r in rows) * 1e3,
        "optimal_two_threads_speedup_median": med(
            r["optimal_s"] / r["optimal_two_threads_s"] for r in rows
        ),
        "bounded_ms_median": med(r["bounded_s"] for r in rows) * 1e3,
        "ta_bvns_ms_median": med(r["ta_bvns_s"] for r in rows) * 1e3,
        "speedup_median": med(ratios),
        "speedup_min": min(ratios),
        "node_ratio_median": med(r["bounded_nodes"] / r["optimal_nodes"] for r in rows),
        "true_gap_max": max(r["true_gap"] for r in rows),
        "proven_gap_median": med(r["proven_gap"] for r in rows),
        "h_start_over_J_median": med(r["h_start_over_J"] for r in rows),
        "ta_bvns_gap_median": med(r["ta_bvns_gap"] for r in rows),
        "rows": rows,
    }
    print(
        f"{name}: optimal {summary['optimal_ms_median']:.1f} ms vs bounded "
        f"{summary['bounded_ms_median']:.1f} ms (median speed-up {summary['speedup_median']:.2f}x, "
        f"min {summary['speedup_min']:.2f}x, nodes x{summary['node_ratio_median']:.3f}), "
        f"true gap max {summary['true_gap_max']:.4f}, h(start)/J* {summary['h_start_over_J_median']:.3f}, "
        f"ta-bvns {summary['ta_bvns_ms_median']:.1f} ms at gap {summary['ta_bvns_gap_median']:.2f}; "
        f"two-thread optimal {summary['optimal_two_threads_ms_median']:.1f} ms "
        f"({summary['optimal_two_threads_speedup_median']:.2f}x)",
        flush=True,
    )
    return summary


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=int, default=4096, help="side of the realistic DEM (0: none)")
    ap.add_argument("--queries", type=int, default=20)
    ap.add_argument("--suboptimality", type=float, default=0.05)
    ap.add_argument("--no-paper", action="store_true", help="skip the paper maps")
    args = ap.parse_args()
    load_before = os.getloadavg()
    out = {"commit": git_commit(), "load_before": load_before, "maps": []}
    if not args.no_paper:
        for size in (50, 100, 200):
            sc = offroad.scenarios.paper(size)
            out["maps"].append(
                run_map(f"paper-{size}", sc.terrain, args.queries, args.suboptimality)
            )
    if args.size > 0:
        t = time.perf_counter()
        terrain = realistic(args.size)
        print(f"realistic {args.size}²: layers in {time.perf_counter() - t:.1f} s", flush=True)
        out["maps"].append(
            run_map(f"realistic-{args.size}", terrain, args.queries, args.suboptimality)
        )
    out["load_after"] = os.getloadavg()
    print(f"load average before {load_before}, after {out['load_after']}")
    RESULTS_DIR.mkdir(exist_ok=True)
    path = RESULTS_DIR / f"bounded-{args.size}.json"
    path.write_text(json.dumps(out, indent=1))
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

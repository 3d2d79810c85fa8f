"""Router rows of issue #11 item 5: exact repeated queries with landmarks against
today's `optimal`, side by side in one run.

Maps: a realistic seeded DEM (`layers_reference.make_dem`: smooth hills, steep
cones, rough patches, tree-block obstacles, the Table 1 surfaces; 4096² by
default) and the paper maps (50, 100, 200 m). Per map: `Router` preprocessing
time (landmark selection and the exact floods), bytes per cell, then 20 random
far-apart queries (both ends passable, start and goal at least half the map's
diagonal apart, and connected), each answered by today's baseline
`offroad.plan(..., "optimal", parallel=False)` (the one-thread search, the
default before the two-thread one), by the default `optimal` (two threads on
large maps) and by `router.plan(...)`; the three `J` must agree to 1e-9 (the
script stops otherwise). Prints the medians (time, expansions) and the ratio, and writes the
raw rows to benchmarks/results/router-<n>.json.

    python3 benchmarks/bench_router.py                 # 4096² + paper maps
    python3 benchmarks/bench_router.py --size 1024 --queries 10

Not run in CI. Run it on a quiet machine (`uptime`); the load is recorded.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
import warnings
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import offroad
from _common import RESULTS_DIR, git_commit
from layers_reference import make_dem

SEED = 20261216


def realistic(n: int) -> offroad.Terrain:
    raw = make_dem(n, SEED + n)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", offroad.fit.FitWarning)
        return offroad.Terrain(
            offroad.Dem(raw["elevation"], cell_size_m=1.0),
            surface=raw["surface"],
            rolling_resistance=raw["rolling_resistance"],
            obstacles=raw["obstacles"],
            seed=SEED,
        )


def far_pairs(terrain: offroad.Terrain, router: offroad.Router, k: int, rng) -> list:
    """`k` pairs of passable cells at least half the diagonal apart, connected (the
    first landmark's forward distances reach both)."""
    rows, cols = terrain.shape
    free = np.argwhere(~terrain.impassable)
    fwd, bwd = router.distances(0)
    diag = float(np.hypot(rows, cols))
    out: list = []
    while len(out) < k:
        a, b = free[rng.integers(0, len(free), 2)]
        if np.hypot(*(a - b)) < 0.5 * diag:
            continue
        if not all(np.isfinite(d[tuple(c)]) for d in (fwd, bwd) for c in (a, b)):
            continue
        out.append((tuple(map(int, a)), tuple(map(int, b))))
    return out


def run_map(name: str, terrain: offroad.Terrain, queries: int, landmarks: int) -> dict:
    t0 = time.perf_counter()
    router = offroad.Router(terrain, landmarks=landmarks, progress=True)
    prep = time.perf_counter() - t0
    rng = np.random.default_rng(SEED)
    rows = []
    for s, g in far_pairs(terrain, router, queries, rng):
        t = time.perf_counter()
        want = offroad.plan(terrain, s, g, "optimal", parallel=False, smooth=False)
        t_opt = time.perf_counter() - t
        t = time.perf_counter()
        two = offroad.plan(terrain, s, g, "optimal", smooth=False)
        t_two = time.perf_counter() - t
        t = time.perf_counter()
        got = router.plan(s, g)
        t_rt = time.perf_counter() - t
        for other, what in ((got, "router"), (two, "two-thread optimal")):
            if abs(other.cost_j - want.cost_j) > 1e-9 * want.cost_j:
                raise SystemExit(
                    f"{name} {s}->{g}: {what} J {other.cost_j} != optimal {want.cost_j}"
                )
        rows.append(
            {
                "start": s,
                "goal": g,
                "J": want.cost_j,
                "optimal_s": t_opt,
                "optimal_two_threads_s": t_two,
                "router_s": t_rt,
                "optimal_nodes": want.search_nodes,
                "optimal_two_threads_nodes": two.search_nodes,
                "router_nodes": got.search_nodes,
                "router_reopenings": got.reopenings,
            }
        )
        print(
            f"  {s}->{g}: optimal {t_opt * 1e3:8.1f} ms {want.search_nodes:>9} nodes | "
            f"two threads {t_two * 1e3:8.1f} ms {two.search_nodes:>9} | "
            f"router {t_rt * 1e3:7.1f} ms {got.search_nodes:>8} nodes ({got.reopenings} reopened)",
            flush=True,
        )
    med = statistics.median
    ratios = [r["optimal_s"] / r["router_s"] for r in rows]
    ratios_two = [r["optimal_two_threads_s"] / r["router_s"] for r in rows]
    summary = {
        "map": name,
        "cells": terrain.shape[0] * terrain.shape[1],
        "landmarks": len(router.landmarks),
        "preprocess_s": prep,
        "bytes_per_cell": router.bytes_per_cell,
        "optimal_ms_median": med(r["optimal_s"] for r in rows) * 1e3,
        "router_ms_median": med(r["router_s"] for r in rows) * 1e3,
        "speedup_median": med(ratios),
        "speedup_min": min(ratios),
        "optimal_two_threads_ms_median": med(r["optimal_two_threads_s"] for r in rows) * 1e3,
        "speedup_vs_two_threads_median": med(ratios_two),
        "optimal_nodes_median": med(r["optimal_nodes"] for r in rows),
        "router_nodes_median": med(r["router_nodes"] for r in rows),
        "rows": rows,
    }
    print(
        f"{name}: preprocessing {prep:.1f} s, {router.bytes_per_cell} B/cell, "
        f"optimal {summary['optimal_ms_median']:.1f} ms vs router {summary['router_ms_median']:.2f} ms "
        f"(median speed-up {summary['speedup_median']:.1f}x, min {summary['speedup_min']:.1f}x), "
        f"nodes {summary['optimal_nodes_median']:.0f} vs {summary['router_nodes_median']:.0f}; "
        f"two-thread optimal {summary['optimal_two_threads_ms_median']:.1f} ms "
        f"(router {summary['speedup_vs_two_threads_median']:.1f}x faster)",
        flush=True,
    )
    return summary


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=int, default=4096, help="side of the realistic DEM (cells)")
    ap.add_argument("--queries", type=int, default=20)
    ap.add_argument("--landmarks", type=int, default=8)
    ap.add_argument("--no-paper", action="store_true", help="skip the paper maps")
    args = ap.parse_args()
    load_before = os.getloadavg()
    out = {"commit": git_commit(), "load_before": load_before, "maps": []}
    if args.size > 0:
        t = time.perf_counter()
        terrain = realistic(args.size)
        print(f"realistic {args.size}²: layers in {time.perf_counter() - t:.1f} s", flush=True)
        out["maps"].append(run_map(f"realistic-{args.size}", terrain, args.queries, args.landmarks))
        del terrain
    if not args.no_paper:
        for size in (50, 100, 200):
            sc = offroad.scenarios.paper(size)
            out["maps"].append(run_map(f"paper-{size}", sc.terrain, args.queries, args.landmarks))
    out["load_after"] = os.getloadavg()
    print(f"load average before {load_before}, after {out['load_after']}")
    RESULTS_DIR.mkdir(exist_ok=True)
    path = RESULTS_DIR / f"router-{args.size}.json"
    path.write_text(json.dumps(out, indent=1))
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

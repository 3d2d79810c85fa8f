"""Benchmark: search time, nodes and memory of the planners, and of exact search against peers.

(a) Every planner on the three paper maps (50, 100, 200 m): search time (the
    core's, median and mean ± std of 30 runs, D15), search nodes, cost. Checked
    while timing: nodes and cost are the same on every run, and no planner's
    terrain cost is below `optimal`'s (24-neighbourhood, a superset of every
    planner's moves). Target: `ta-bvns` on 200 m well under 1 ms.
(b) Exact search corner to corner on 1000², 2000², 4000² random cost rasters
    (costs in [1, 10], ~10 % blocked), each tool in a fresh subprocess (peak RSS
    delta / cells): offroad `plan_on_costmap` (with and without corner cutting)
    and `optimal` on a flat Terrain made from the raster, against
    `scipy.sparse.csgraph.dijkstra` on prebuilt CSR graphs of the same directed
    edge costs (the query timed alone), scikit-image `MCP_Geometric`, tcod's
    `AStar` and pyastar2d (see planners_peers.py for whose model each solves).
    Target: offroad ≥ 2× faster than the fastest exact peer on the same cost model (scipy on a
    prebuilt CSR graph of the very same directed edges), one-thread and with parallel=True.

    pip install --target benchmarks/.peers scikit-image tcod pyastar2d
    python benchmarks/bench_planners.py            # full
    python benchmarks/bench_planners.py --quick    # 300², 600², 5 runs per map
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _common
import planners_peers as peers

SEED = 20261215
REL_TOL = 1e-9
PEER_TOOLS = ("scipy-avg", "scipy-dest", "skimage", "tcod", "pyastar2d")
OURS = (
    "offroad-costmap",
    "offroad-costmap-par",
    "offroad-costmap-cc",
    "offroad-optimal",
    "offroad-optimal-par",
)


def _offroad_costmap(cost, start, goal, repeats, cc, parallel=False):
    import offroad

    times, core = [], []
    for _ in range(repeats):
        t0 = time.perf_counter()
        r = offroad.plan_on_costmap(
            cost, start, goal, corner_cutting=cc, record_closed=False, parallel=parallel
        )
        times.append((time.perf_counter() - t0) * 1e3)
        core.append(r.search_time_ms)
    return {
        "ms": statistics.median(times),
        "core_ms": statistics.median(core),
        "cost": r.cost_j,
        "path_cost": peers.path_cost(cost, r.cells, "avg"),
        "nodes": r.search_nodes,
        "corner_cuts": peers.corner_cut(r.cells, cost),
    }


def _offroad_optimal(cost, start, goal, repeats, parallel=False):
    import offroad

    blocked = ~np.isfinite(cost)
    fr = np.where(blocked, 0.05, cost / 100.0)
    t0 = time.perf_counter()
    terrain = offroad.Terrain(np.zeros(cost.shape), rolling_resistance=fr, obstacles=blocked)
    build_ms = (time.perf_counter() - t0) * 1e3
    times, core = [], []
    for _ in range(repeats):
        t0 = time.perf_counter()
        r = offroad.plan(
            terrain,
            start,
            goal,
            planner="optimal",
            optimal_neighbourhood=8,
            record_closed=False,
            parallel=parallel,
        )
        times.append((time.perf_counter() - t0) * 1e3)
        core.append(r.search_time_ms)
    dest = 100.0 * (cost / 100.0)  # = the terrain's surface_cost, C·f_r
    return {
        "ms": statistics.median(times),
        "core_ms": statistics.median(core),
        "terrain_build_ms": build_ms,
        "cost": r.cost_j,
        "path_cost": peers.path_cost(dest, r.cells, "dest"),
        "nodes": r.search_nodes,
        "corner_cuts": peers.corner_cut(r.cells, cost),
    }


def _scipy(cost, start, goal, model, cc=False):
    n = cost.shape[1]
    if model == "dest":
        cost = 100.0 * (cost / 100.0)
    t0 = time.perf_counter()
    g = peers.build_csr(cost, model, cc)
    build_ms = (time.perf_counter() - t0) * 1e3
    d, ms, settled = peers.dijkstra_cost(g, start[0] * n + start[1], goal[0] * n + goal[1])
    return {"ms": ms, "graph_build_ms": build_ms, "cost": d, "nodes": settled, "edges": g.nnz}


def worker(spec: dict) -> dict:
    """Runs one tool on one raster (loaded from .npy) and reports time, cost and memory."""
    tool = spec["tool"]
    if tool in ("skimage", "tcod", "pyastar2d"):
        _common.add_peers_path()
    import offroad  # noqa: F401 - imported before the baseline, as every tool's libraries

    rss0 = _common.rss_bytes()
    cost = np.load(spec["path"])
    n = cost.shape[0]
    start, goal = (0, 0), (n - 1, n - 1)
    repeats = spec["repeats"]
    if tool in ("tcod", "pyastar2d", "skimage"):
        # Imported (and their inputs made) before the memory baseline.
        if tool == "skimage":
            from skimage.graph import MCP_Geometric  # noqa: F401
        elif tool == "tcod":
            import tcod.path  # noqa: F401

            arg = np.where(np.isfinite(cost), cost, 0.0).astype(np.float32)
        else:
            import pyastar2d  # noqa: F401

            arg = cost.astype(np.float32)
    rss1 = _common.rss_bytes()
    if tool == "offroad-costmap":
        out = _offroad_costmap(cost, start, goal, repeats, cc=False)
    elif tool == "offroad-costmap-par":
        out = _offroad_costmap(cost, start, goal, repeats, cc=False, parallel=True)
    elif tool == "offroad-costmap-cc":
        out = _offroad_costmap(cost, start, goal, repeats, cc=True)
    elif tool == "offroad-optimal":
        out = _offroad_optimal(cost, start, goal, repeats)
    elif tool == "offroad-optimal-par":
        out = _offroad_optimal(cost, start, goal, repeats, parallel=True)
    elif tool == "scipy-avg":
        out = _scipy(cost, start, goal, "avg")
    elif tool == "scipy-dest":
        out = _scipy(cost, start, goal, "dest")
    elif tool == "scipy-models":
        out = {"ms": 0.0}
        for model in ("avg", "dest", "flat"):
            for cc in (False, True):
                r = _scipy(cost, start, goal, model, cc)
                out[f"{model}{'-cc' if cc else ''}"] = r["cost"]
    elif tool == "skimage":
        runs = [peers.run_skimage(cost, start, goal) for _ in range(repeats)]
        out = {**runs[-1], "ms": statistics.median(r["ms"] for r in runs)}
    elif tool == "tcod":
        runs = [peers.run_tcod(arg, cost, start, goal) for _ in range(repeats)]
        out = {**runs[-1], "ms": statistics.median(r["ms"] for r in runs)}
    elif tool == "pyastar2d":
        runs = [peers.run_pyastar2d(arg, cost, start, goal) for _ in range(repeats)]
        out = {**runs[-1], "ms": statistics.median(r["ms"] for r in runs)}
    else:
        raise ValueError(f"unknown tool {tool}")
    peak = _common.peak_rss_bytes()
    out.update(
        tool=tool,
        size=n,
        repeats=repeats,
        bytes_per_cell=(peak - rss1) / cost.size,
        bytes_per_cell_with_raster=(peak - rss0) / cost.size,
    )
    return out


def paper_maps(runs: int) -> list[dict]:
    """Part (a): every planner on the three paper maps, `runs` runs each."""
    import offroad

    rows = []
    for size in (50, 100, 200):
        sc = offroad.scenarios.paper(size)
        per = {}
        for planner in offroad.PLANNERS:
            times, nodes, costs = [], set(), set()
            for _ in range(runs):
                r = offroad.plan(
                    sc.terrain, sc.start, sc.goal, planner=planner, record_closed=False
                )
                times.append(r.search_time_ms)
                nodes.add(r.search_nodes)
                costs.add(r.terrain_cost)
            per[planner] = {
                "map_m": size,
                "planner": planner,
                "median_ms": statistics.median(times),
                "mean_ms": statistics.mean(times),
                "std_ms": statistics.stdev(times) if runs > 1 else 0.0,
                "nodes": r.search_nodes,
                "terrain_cost": r.terrain_cost,
                "cost_j": r.cost_j,
                "length_m": r.length_m,
                "cells": len(r.cells),
                "deterministic": len(nodes) == 1 and len(costs) == 1,
            }
        best = per["optimal"]["terrain_cost"]
        for p in per.values():
            p["gap_vs_optimal"] = p["terrain_cost"] / best - 1.0
            p["not_below_optimal"] = p["terrain_cost"] >= best * (1 - REL_TOL)
            rows.append(p)
    return rows


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="300² and 600² rasters, 5 runs per map")
    ap.add_argument("--worker", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.worker:
        print(json.dumps(worker(json.loads(args.worker))))
        return 0
    meta = _common.metadata(SEED, args.quick)
    print(
        f"bench_planners: {meta['cpu']} ({meta['cores']} cores), commit {meta['git_commit'][:12]}"
    )
    print("(a) paper maps")
    paper = paper_maps(5 if args.quick else 30)
    for p in paper:
        print(
            f"  {p['map_m']:>4} m {p['planner']:<9} {p['median_ms']:9.3f} ms "
            f"({p['mean_ms']:.3f} ± {p['std_ms']:.3f})  nodes {p['nodes']:>6}  "
            f"cost {p['terrain_cost']:10.2f}  gap {p['gap_vs_optimal']:+.2%}  "
            f"det={p['deterministic']} ≥opt={p['not_below_optimal']}",
            flush=True,
        )
    sizes = (300, 600) if args.quick else (1000, 2000, 4000)
    repeats = {300: 3, 600: 3, 1000: 5, 2000: 3, 4000: 1}
    print("(b) exact search on random rasters")
    raster_runs = []
    with tempfile.TemporaryDirectory(prefix="offroad-bench-") as tmp:
        for n in sizes:
            path = Path(tmp) / f"raster{n}.npy"
            np.save(path, peers.make_raster(n, SEED + n))
            tools = [*OURS, *PEER_TOOLS] + (["scipy-models"] if n == sizes[0] else [])
            for tool in tools:
                spec = {"path": str(path), "tool": tool, "repeats": repeats[n]}
                r = _common.run_worker(Path(__file__), spec, timeout_s=900)
                r.setdefault("tool", tool)
                r.setdefault("size", n)
                raster_runs.append(r)
                if "error" in r:
                    print(f"  {n}² {tool}: SKIPPED ({r['error']})", flush=True)
                else:
                    print(
                        f"  {n}² {tool:<19} {r['ms']:10.1f} ms  cost {r.get('cost', 0):.6f}  "
                        f"{r['bytes_per_cell']:6.1f} B/cell",
                        flush=True,
                    )
            path.unlink()
    from tables import planner_summary, print_planner_summary

    summary = planner_summary(paper, raster_runs, sizes)
    payload = {
        "benchmark": "planners",
        "meta": meta,
        "paper": paper,
        "rasters": raster_runs,
        "summary": summary,
    }
    out = _common.write_results("planners-quick" if args.quick else "planners", payload)
    print_planner_summary(summary)
    print(f"raw results: {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

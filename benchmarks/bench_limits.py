"""Resource limits: how far `max_time_ms` and `max_expansions` overshoot, and the memory
of one plan per cell (peak RSS delta in a fresh subprocess). Measures and prints only.

    python benchmarks/bench_limits.py [--size 1000] [--repeats 5]
"""

from __future__ import annotations

import argparse
import json
import platform
import resource
import subprocess
import sys
import time

import numpy as np

CHILD = """
import sys, numpy as np, offroad
size, planner = int(sys.argv[1]), sys.argv[2]
rng = np.random.default_rng(1)
ob = rng.random((size, size)) < 0.25
ob[0, 0] = ob[-1, -1] = False
t = offroad.Terrain(offroad.Dem(rng.random((size, size)) * 0.3), obstacles=ob, seed=1)
def hwm():
    for line in open('/proc/self/status'):
        if line.startswith('VmHWM:'):
            return int(line.split()[1]) * 1024
def rss():
    for line in open('/proc/self/status'):
        if line.startswith('VmRSS:'):
            return int(line.split()[1]) * 1024
with open('/proc/self/clear_refs', 'w') as f:
    f.write('5')  # Linux: reset the peak RSS to the current RSS
before = rss()
try:
    offroad.plan(t, (0, 0), (size - 1, size - 1), planner=planner)
except offroad.NoPathError:
    pass
print(hwm() - before)
"""


def overshoot(size: int, repeats: int) -> dict:
    import offroad

    rng = np.random.default_rng(1)
    ob = rng.random((size, size)) < 0.25  # a random maze: long searches
    ob[0, 0] = ob[-1, -1] = False
    t = offroad.Terrain(offroad.Dem(rng.random((size, size)) * 0.3), obstacles=ob, seed=1)
    s, g = (0, 0), (size - 1, size - 1)
    out: dict = {"time": {}, "expansions": {}}
    for planner in offroad.PLANNERS:
        over_ms, over_n, inner = [], [], []
        for limit_ms in (0.5, 2.0, 10.0):
            for _ in range(repeats):
                t0 = time.perf_counter()
                try:
                    offroad.plan(t, s, g, planner=planner, max_time_ms=limit_ms)
                    continue  # finished inside the limit: no overshoot to measure
                except offroad.PlannerTimeoutError as e:
                    inner.append(
                        float(str(e).split(" expansions and ")[1].split(" ms")[0]) - limit_ms
                    )
                except offroad.NoPathError:
                    continue
                over_ms.append((time.perf_counter() - t0) * 1e3 - limit_ms)
        for limit_n in (10, 1000, 10000):
            try:
                offroad.plan(t, s, g, planner=planner, max_expansions=limit_n)
            except offroad.PlannerTimeoutError as e:
                n = int(str(e).split("after ")[1].split(" ")[0])
                over_n.append(n - limit_n)
        out["time"][planner] = {
            "n": len(over_ms),
            "max_ms": max(over_ms, default=float("nan")),
            "median_ms": float(np.median(over_ms)) if over_ms else float("nan"),
            "search_max_ms": max(inner, default=float("nan")),
        }
        out["expansions"][planner] = {"max_over": max(over_n, default=0), "n": len(over_n)}
    return out


def memory(size: int) -> dict:
    import offroad

    out = {}
    for planner in offroad.PLANNERS:
        p = subprocess.run(
            [sys.executable, "-c", CHILD, str(size), planner],
            capture_output=True,
            text=True,
            check=True,
        )
        delta = int(p.stdout.strip())
        out[planner] = {"peak_rss_delta_bytes": delta, "bytes_per_cell": delta / size**2}
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--size", type=int, default=1000)
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    commit = subprocess.run(
        ["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True
    ).stdout.strip()
    meta = {
        "size": args.size,
        "commit": commit,
        "host": platform.node(),
        "cpu": platform.processor() or platform.machine(),
        "python": platform.python_version(),
        "self_maxrss_kib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss,
    }
    res = {
        "meta": meta,
        "overshoot": overshoot(args.size, args.repeats),
        "memory": memory(args.size),
    }
    print(f"map {args.size} x {args.size}, commit {commit}")
    print(
        f"{'planner':10} {'call over max (ms)':>20} {'median (ms)':>12} "
        f"{'search over (ms)':>17} {'exp. over':>10} {'B/cell':>8}"
    )
    for p in res["memory"]:
        tm, ex, mem = (
            res["overshoot"]["time"][p],
            res["overshoot"]["expansions"][p],
            res["memory"][p],
        )
        print(
            f"{p:10} {tm['max_ms']:>20.3f} {tm['median_ms']:>12.3f} {tm['search_max_ms']:>17.3f} "
            f"{ex['max_over']:>10d} "
            f"{mem['bytes_per_cell']:>8.1f}"
        )
    print(json.dumps(res))


if __name__ == "__main__":
    main()

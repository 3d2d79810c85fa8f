"""Feasibility of smoothed paths on the paper scenarios (docs/smoothing.md).

For sizes 50/100/200 x seeds 0-4 x planners (ta-bvns, optimal, ta-astar) x smoothers, plans,
filters, repairs and smooths with the defaults and counts the paths whose every sample passes
every check. Prints a table; `--json PATH` also writes the raw rows. Deterministic: no timing.

    python benchmarks/smoothing_feasibility.py [--no-repair] [--inflate] [--json out.json]
"""

from __future__ import annotations

import argparse
import collections
import json

import offroad

PLANNERS = ("ta-bvns", "optimal", "ta-astar")


def measure(repair: bool, seeds: int = 5, inflate: bool = False) -> list[dict]:
    rows = []
    params = offroad.SmoothParams(repair_corners=repair)
    for size in (50, 100, 200):
        for seed in range(seeds):
            sc = offroad.scenarios.paper(size, seed=seed)
            for p in PLANNERS:
                r = offroad.plan(
                    sc.terrain, sc.start, sc.goal, planner=p, inflate_by_vehicle=inflate
                )
                for sm in offroad.SMOOTHERS:
                    s = offroad.smooth(sc.terrain, r, smoother=sm, smooth_params=params)
                    kinds = dict(collections.Counter(v.kind for v in s.violations))
                    rows.append(
                        {
                            "size": size,
                            "seed": seed,
                            "planner": p,
                            "smoother": sm,
                            "feasible": bool(s.feasible),
                            "key_cells": len(s.key_cells),
                            "violations": kinds,
                        }
                    )
    return rows


def table(rows: list[dict]) -> list[str]:
    out = ["| map | planner | smoother | feasible |", "|---|---|---|---|"]
    groups: dict[tuple, list[bool]] = collections.defaultdict(list)
    for r in rows:
        groups[(r["size"], r["planner"], r["smoother"])].append(r["feasible"])
    for (size, p, sm), fs in groups.items():
        out.append(f"| {size} | {p} | {sm} | {sum(fs)}/{len(fs)} |")
    for sm in offroad.SMOOTHERS:
        fs = [r["feasible"] for r in rows if r["smoother"] == sm]
        out.append(f"| all | all | {sm} | {sum(fs)}/{len(fs)} ({sum(fs) / len(fs):.0%}) |")
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--no-repair", action="store_true", help="smooth without the corner-repair pass"
    )
    ap.add_argument(
        "--inflate", action="store_true", help="plan with inflate_by_vehicle=True (the footprint)"
    )
    ap.add_argument("--json", help="write the raw rows here")
    args = ap.parse_args()
    rows = measure(repair=not args.no_repair, inflate=args.inflate)
    print("\n".join(table(rows)))
    if args.json:
        with open(args.json, "w", encoding="utf-8") as f:
            json.dump(rows, f, indent=1)


if __name__ == "__main__":
    main()

"""Paper check: the steering angle before and after node filtering and smoothing.

On the three paper scenarios (50, 100, 200 m), the raw `ta-bvns` path's max
steering angle in the paper's reading (D13: the max turn angle at a grid
corner, 45° or 90°) against the smoothed path's front-wheel angle
`atan(L·κ_max)` (L = 2.8 m), after node filtering (D11) and each smoother
(`bezier`, D12; `g2`). Targets per line: reduction ≥ 60 % (the paper reports
63-65 %) and κ_max < 0.15 1/m. Raw results: benchmarks/results/smoothing.json.

    python benchmarks/paper_check_smoothing.py [--quick]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _common

SEED = 0  # the scenarios' default seed
REDUCTION_MIN = 0.60
KAPPA_MAX = 0.15


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="the 50 and 100 m maps only")
    args = ap.parse_args()
    import offroad

    meta = _common.metadata(SEED, args.quick)
    sizes = (50, 100) if args.quick else (50, 100, 200)
    rows = []
    for size in sizes:
        sc = offroad.scenarios.paper(size, seed=SEED)
        r = offroad.plan(sc.terrain, sc.start, sc.goal, planner="ta-bvns", record_closed=False)
        raw = offroad.evaluate(sc.terrain, r)
        for smoother in offroad.SMOOTHERS:
            sp = offroad.smooth(sc.terrain, r, smoother=smoother)
            m = offroad.evaluate(sc.terrain, sp)
            reduction = 1.0 - m.max_steering_deg / raw.max_turn_deg if raw.max_turn_deg else 0.0
            rows.append(
                {
                    "map_m": size,
                    "smoother": smoother,
                    "raw_cells": len(r.cells),
                    "key_cells": len(sp.key_cells),
                    "raw_max_turn_deg": raw.max_turn_deg,
                    "smoothed_max_steering_deg": m.max_steering_deg,
                    "smoothed_max_curvature": m.max_curvature,
                    "smoothed_max_turn_deg": m.max_turn_deg,
                    "reduction": reduction,
                    "raw_length_m": raw.length_2d_m,
                    "smoothed_length_m": m.length_2d_m,
                    "raw_terrain_cost": raw.terrain_cost,
                    "smoothed_terrain_cost": m.terrain_cost,
                    "feasible": sp.feasible,
                    "violations": len(sp.violations),
                    "filter_ms": sp.filter_time_ms,
                    "smooth_ms": sp.smooth_time_ms,
                    "pass": reduction >= REDUCTION_MIN and m.max_curvature < KAPPA_MAX,
                }
            )
    print(
        f"{'map':>5} {'smoother':<8} {'raw °':>6} {'smooth °':>9} {'reduct.':>8} "
        f"{'κmax 1/m':>9} {'keys':>5} {'len raw→smooth m':>18} {'feasible':>8}  result"
    )
    for x in rows:
        print(
            f"{x['map_m']:>4}m {x['smoother']:<8} {x['raw_max_turn_deg']:6.1f} "
            f"{x['smoothed_max_steering_deg']:9.2f} {x['reduction']:8.1%} "
            f"{x['smoothed_max_curvature']:9.4f} {x['key_cells']:>5} "
            f"{x['raw_length_m']:8.1f} → {x['smoothed_length_m']:7.1f} {x['feasible']!s:>8}  "
            f"{'PASS' if x['pass'] else 'FAIL'}"
        )
    out = _common.write_results(
        "smoothing-quick" if args.quick else "smoothing", {"meta": meta, "rows": rows}
    )
    print(f"raw results: {out}")
    return 0 if all(x["pass"] for x in rows) else 1


if __name__ == "__main__":
    sys.exit(main())

"""The crossed-cell cost model of D4 (issue #10): what the 24-move optimum gains over the
8-move one, and what the exact integral costs `optimal` in time against the previous release.

    python benchmarks/bench_cost_model.py table                    # 24 vs 8 moves (~1 min)
    python benchmarks/bench_cost_model.py speed --v1-site DIR      # ours vs v1 (~5 min)

`table` plans `optimal` with 24 and with 8 moves on the paper maps (50, 100, 200 m; seeds
0-4) and on matplotlib's Jacksboro DEM (loaded as an EPSG:4326 GeoTIFF, metre cells at its
centre latitude, corner to corner), and prints J, length and the relative differences.

`speed` times `optimal` (24 moves, one thread, `record_closed=False`) on seeded terrain-like
rasters (`layers_reference.make_dem`: relief, steep cones, rough patches, obstacles, the six
surface classes) with this build and with the previous release installed into `--v1-site`
(`git worktree add /tmp/offroad-v1 2c76db8 && pip install --no-deps --target
/tmp/offroad-v1-site /tmp/offroad-v1`; `--ours-site` likewise for this build, else the
installed offroad). Each build runs in its own subprocess, the two
alternating, `--repeats` times each; the median core search time (`search_time_ms`) of each
is compared. The load average before and after is printed: time only on a quiet machine.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent


def _j(r) -> float:
    """J of a result of either build (v1 named it `cost_J`)."""
    return float(r.cost_j if hasattr(r, "cost_j") else r.cost_J)


def _length_m(cells, cell_size_m) -> float:
    d = np.diff(np.asarray(cells, dtype=float), axis=0)
    dx, dy = cell_size_m
    return float(np.hypot(d[:, 0] * dy, d[:, 1] * dx).sum())


def jacksboro_terrain():
    """The Jacksboro fault DEM (matplotlib's sample data) as an EPSG:4326 GeoTIFF DEM."""
    import offroad
    import rasterio
    from matplotlib import cbook
    from rasterio.transform import Affine

    src = cbook.get_sample_data("jacksboro_fault_dem.npz")
    z = np.asarray(src["elevation"]).astype(np.float64)
    deg_x, deg_y = float(src["dx"]), float(src["dy"])
    north = max(float(src["ymin"]), float(src["ymax"]))
    transform = Affine(deg_x, 0.0, float(src["xmin"]), 0.0, -deg_y, north)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "jacksboro.tif"
        profile = {"driver": "GTiff", "height": z.shape[0], "width": z.shape[1], "count": 1}
        profile |= {"dtype": "float64", "crs": "EPSG:4326", "transform": transform}
        with rasterio.open(path, "w", **profile) as dst:
            dst.write(z, 1)
        return offroad.Terrain(offroad.load_dem(path))


def _corners(terrain):
    """The passable cells nearest the north-west and south-east corners."""
    free = np.argwhere(~terrain.impassable)
    rows, cols = terrain.shape
    a = free[np.argmin(free[:, 0] + free[:, 1])]
    b = free[np.argmin((rows - 1 - free[:, 0]) + (cols - 1 - free[:, 1]))]
    return tuple(map(int, a)), tuple(map(int, b))


def table(seeds: int) -> None:
    import offroad

    cases = [
        (f"paper {size} m, seed {seed}", offroad.scenarios.paper(size, seed))
        for size in (50, 100, 200)
        for seed in range(seeds)
    ]
    print(
        "| map | J (8 moves) | J (24 moves) | J 24 vs 8 | length 8 (m) | length 24 (m) | length 24 vs 8 |"
    )
    print("| --- | ---: | ---: | ---: | ---: | ---: | ---: |")
    rows = [(name, sc.terrain, sc.start, sc.goal) for name, sc in cases]
    jt = jacksboro_terrain()
    rows.append(("Jacksboro DEM, corner to corner", jt, *_corners(jt)))
    gains = []
    for name, t, start, goal in rows:
        r8 = offroad.plan(t, start, goal, "optimal", optimal_neighbourhood=8, record_closed=False)
        r24 = offroad.plan(t, start, goal, "optimal", record_closed=False)
        j8, j24 = _j(r8), _j(r24)
        l8, l24 = _length_m(r8.cells, t.cell_size_m), _length_m(r24.cells, t.cell_size_m)
        gains.append((j24 / j8 - 1.0, l24 / l8 - 1.0))
        print(
            f"| {name} | {j8:.2f} | {j24:.2f} | {100 * (j24 / j8 - 1):+.2f} % | {l8:.1f} | "
            f"{l24:.1f} | {100 * (l24 / l8 - 1):+.2f} % |"
        )
    dj = [g[0] for g in gains]
    dl = [g[1] for g in gains]
    print(
        f"\nJ 24 vs 8: median {100 * statistics.median(dj):+.2f} %, "
        f"range {100 * min(dj):+.2f} … {100 * max(dj):+.2f} %; length: median "
        f"{100 * statistics.median(dl):+.2f} %, range {100 * min(dl):+.2f} … {100 * max(dl):+.2f} %"
    )


WORKER = """
import json, sys, time
import numpy as np
import offroad
spec = json.loads(sys.argv[1])
d = np.load(spec["npz"])
t = offroad.Terrain(d["elevation"], surface=d["surface"],
                    rolling_resistance=d["rolling_resistance"], obstacles=d["obstacles"])
start, goal = tuple(spec["start"]), tuple(spec["goal"])
offroad.plan(t, start, goal, planner="optimal", record_closed=False)  # warm-up
out = []
for _ in range(spec["repeats"]):
    r = offroad.plan(t, start, goal, planner="optimal", record_closed=False)
    out.append(r.search_time_ms)
j = float(r.cost_j if hasattr(r, "cost_j") else r.cost_J)
print(json.dumps({"ms": out, "nodes": r.search_nodes, "j": j, "file": offroad.__file__}))
"""


def _run(site: str | None, spec: dict) -> dict:
    env = dict(os.environ)
    if site is not None:
        env["PYTHONPATH"] = site
    else:
        env.pop("PYTHONPATH", None)
    out = subprocess.run(
        [sys.executable, "-c", WORKER, json.dumps(spec)],
        env=env,
        cwd=tempfile.gettempdir(),  # not the repository: `import offroad` is the installed one
        capture_output=True,
        text=True,
        check=True,
    )
    return json.loads(out.stdout.strip().splitlines()[-1])


def speed(v1_site: str, ours_site: str | None, sizes: list[int], repeats: int, rounds: int) -> None:
    sys.path.insert(0, str(HERE))
    from layers_reference import make_dem

    print(f"load average before: {os.getloadavg()}")
    print("| raster | ours (ms) | v1 (ms) | ours / v1 | nodes ours / v1 | J ours / v1 |")
    print("| --- | ---: | ---: | ---: | ---: | ---: |")
    with tempfile.TemporaryDirectory() as tmp:
        for n in sizes:
            npz = Path(tmp) / f"dem{n}.npz"
            dem = make_dem(n, 20261216)
            np.savez(npz, **dem)
            free = ~dem["obstacles"]
            start = next((i, i) for i in range(n) if free[i, i])
            goal = next((n - 1 - i, n - 1 - i) for i in range(n) if free[n - 1 - i, n - 1 - i])
            spec = {"npz": str(npz), "start": start, "goal": goal, "repeats": repeats}
            ours, v1 = [], []
            for _ in range(rounds):
                a, b = _run(ours_site, spec), _run(v1_site, spec)
                ours += a["ms"]
                v1 += b["ms"]
            mo, mv = statistics.median(ours), statistics.median(v1)
            print(
                f"| {n}² | {mo:.0f} | {mv:.0f} | {mo / mv:.2f}× | {a['nodes']} / {b['nodes']} | "
                f"{a['j']:.1f} / {b['j']:.1f} |"
            )
            print(f"  (ours from {a['file']}, v1 from {b['file']}; runs {len(ours)} each)")
    print(f"load average after: {os.getloadavg()}")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    t = sub.add_parser("table")
    t.add_argument("--seeds", type=int, default=5)
    s = sub.add_parser("speed")
    s.add_argument("--v1-site", required=True)
    s.add_argument(
        "--ours-site", help="a --target install of this build (default: the installed offroad)"
    )
    s.add_argument("--sizes", type=int, nargs="+", default=[1000, 2000])
    s.add_argument("--repeats", type=int, default=3)
    s.add_argument("--rounds", type=int, default=2)
    args = ap.parse_args()
    if args.cmd == "table":
        table(args.seeds)
    else:
        speed(args.v1_site, args.ours_site, args.sizes, args.repeats, args.rounds)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

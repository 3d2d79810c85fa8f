"""Accumulated-cost surfaces against Whitebox Workflows `cost_distance` and GRASS
`r.cost` on the same cost raster and model (issue #13 item 1).

The raster is a seeded smooth random cost (0.2-5 per metre) with 3 % blocked
cells; one source near the centre. The model of all three is d·(c_a + c_b)/2 over
the 8 moves with corner cutting (`cost_surface_on_costmap(..., corner_cutting=True)`);
`r.cost` counts d in cells, so offroad runs with 1 m cells for that comparison
(the timings do not depend on the unit). Each tool runs in its own process, the
input already loaded (offroad and Whitebox) or imported into the GRASS database
(r.cost), and only the call is timed; the best of `--repeat` runs is kept. Peak
memory is the largest peak RSS of one call (VmHWM, reset with /proc/self/clear_refs
before each call) over the RSS before it, per cell (Whitebox's includes its output
copied to numpy). The
outputs are checked equal (max relative difference).

Not run in CI. Needs `pip install whitebox-workflows` (the test extra) and
`apt-get install grass-core` (skipped with a note when missing).

    python3 benchmarks/bench_cost_surface.py [--sizes 1000 2000] [--repeat 3]
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent


def make_cost(n: int, seed: int = 1) -> np.ndarray:
    rng = np.random.default_rng(seed)
    coarse = rng.uniform(0.2, 5.0, (n // 16 + 2, n // 16 + 2))
    cost = np.kron(coarse, np.ones((16, 16)))[:n, :n]
    cost = 0.7 * cost + 0.3 * rng.uniform(0.2, 5.0, (n, n))
    cost[rng.random((n, n)) < 0.03] = np.nan
    src = (n // 2, n // 2)
    cost[src] = 1.0
    cost[0, 0] = cost[-1, -2] = 1.0
    return cost


def _status_kib(field: str) -> int:
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith(field + ":"):
            return int(line.split()[1])
    raise RuntimeError(f"no {field} in /proc/self/status")


def _reset_peak() -> int:
    """Resets the process's peak RSS to its current RSS (Linux `clear_refs` 5); returns
    the current RSS in KiB, the baseline of the next peak."""
    Path("/proc/self/clear_refs").write_text("5")
    return _status_kib("VmRSS")


def _peak_kib() -> int:
    return _status_kib("VmHWM")


def worker(tool: str, path: str, repeat: int, cell_m: float) -> dict[str, float]:
    """Runs one tool in this process: best time, peak extra bytes, the result's checksum file."""
    cost = np.load(path)
    n = cost.shape[0]
    src = (n // 2, n // 2)
    out = Path(path).with_suffix(f".{tool}.npy")
    if tool == "offroad":
        import offroad

        best, peak = np.inf, 0.0
        acc = None
        for _ in range(repeat):
            acc = None
            base = _reset_peak()
            t = time.perf_counter()
            s = offroad.cost_surface_on_costmap(
                cost, src, cell_size_m=cell_m, corner_cutting=True, allocation=False
            )
            best = min(best, time.perf_counter() - t)
            peak = max(peak, (_peak_kib() - base) * 1024.0)
            acc = s.cost
            del s
        np.save(out, acc)
    elif tool == "whitebox":
        import rasterio
        import whitebox_workflows as wbw
        from affine import Affine

        tif = Path(path).with_suffix(".tif")
        srcf = Path(path).with_suffix(".src.tif")
        profile = dict(
            driver="GTiff", height=n, width=n, count=1, dtype="float64", nodata=-9999.0,
            crs="EPSG:32633", transform=Affine(cell_m, 0, 500000.0, 0, -cell_m, 4100000.0),
        )  # fmt: skip
        with rasterio.open(tif, "w", **profile) as ds:
            ds.write(np.where(np.isnan(cost), -9999.0, cost), 1)
        one = np.zeros_like(cost)
        one[src] = 1.0
        with rasterio.open(srcf, "w", **profile) as ds:
            ds.write(one, 1)
        wbe = wbw.WbEnvironment()
        wbe.verbose = False
        c, s0 = wbe.read_raster(str(tif)), wbe.read_raster(str(srcf))
        del cost, one
        best, peak = np.inf, 0.0
        acc = None
        for _ in range(repeat):
            acc = None
            base = _reset_peak()
            t = time.perf_counter()
            acc_r, back_r = wbe.cost_distance(s0, c)
            best = min(best, time.perf_counter() - t)
            acc = acc_r.to_numpy()
            peak = max(peak, (_peak_kib() - base) * 1024.0)
            del acc_r, back_r
        np.save(out, np.where(acc < 0, np.inf, acc))
    else:
        raise SystemExit(f"unknown tool {tool}")
    return {"seconds": best, "peak_bytes_per_cell": peak / cost_cells(n)}


def cost_cells(n: int) -> int:
    return n * n


def run_worker(tool: str, path: Path, repeat: int, cell_m: float) -> dict[str, float]:
    cmd = [sys.executable, __file__, "--worker", tool, str(path), str(repeat), str(cell_m)]
    done = subprocess.run(cmd, capture_output=True, text=True, check=True)
    return json.loads(done.stdout.strip().splitlines()[-1])


def run_grass(path: Path, repeat: int, work: Path) -> dict[str, float] | None:
    """r.cost in a fresh GRASS location: import (not timed), then the best of `repeat` calls."""
    grass = shutil.which("grass")
    if grass is None:
        print("  r.cost: GRASS not installed (apt-get install grass-core), skipped")
        return None
    cost = np.load(path)
    n = cost.shape[0]
    import rasterio
    from affine import Affine

    tif = work / f"grass_{n}.tif"
    profile = dict(
        driver="GTiff", height=n, width=n, count=1, dtype="float64", nodata=-9999.0,
        crs="EPSG:32633", transform=Affine(1.0, 0, 500000.0, 0, -1.0, 4100000.0),
    )  # fmt: skip
    with rasterio.open(tif, "w", **profile) as ds:
        ds.write(np.where(np.isnan(cost), -9999.0, cost), 1)
    x, y = 500000.0 + n // 2 + 0.5, 4100000.0 - (n // 2 + 0.5)
    loc = work / f"grassdb_{n}" / "loc"
    subprocess.run([grass, "-c", "EPSG:32633", str(loc), "-e"], capture_output=True, check=True)
    out = path.with_suffix(".rcost.tif")
    script = work / f"rcost_{n}.py"
    script.write_text(
        "import resource, subprocess, time, json\n"
        f"subprocess.run(['r.in.gdal', 'input={tif}', 'output=cost', '--overwrite', '--quiet'], check=True)\n"
        "subprocess.run(['g.region', 'raster=cost'], check=True)\n"
        "best = float('inf')\n"
        f"for _ in range({repeat}):\n"
        "    t = time.perf_counter()\n"
        f"    subprocess.run(['r.cost', 'input=cost', 'output=acc', 'start_coordinates={x},{y}', "
        "'--overwrite', '--quiet'], check=True)\n"
        "    best = min(best, time.perf_counter() - t)\n"
        "peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss * 1024.0\n"
        f"subprocess.run(['r.out.gdal', 'input=acc', 'output={out}', 'type=Float64', '-c', "
        "'--overwrite', '--quiet'], check=True)\n"
        "print(json.dumps({'seconds': best, 'peak_bytes_per_cell_total': peak / "
        f"{n * n}}}))\n"
    )
    done = subprocess.run(
        [grass, str(loc / "PERMANENT"), "--exec", sys.executable, str(script)],
        capture_output=True,
        text=True,
        check=True,
    )
    line = [ln for ln in done.stdout.splitlines() if ln.startswith("{")][-1]
    with rasterio.open(out) as ds:
        acc = ds.read(1, masked=True).filled(np.inf)
    np.save(path.with_suffix(".rcost.npy"), acc)
    return json.loads(line)


def max_rel_diff(a: np.ndarray, b: np.ndarray) -> float:
    ok = np.isfinite(a) & np.isfinite(b)
    agree = np.array_equal(np.isfinite(a), np.isfinite(b))
    d = float(np.max(np.abs(a[ok] - b[ok]) / np.maximum(np.abs(b[ok]), 1e-12)))
    return d if agree else float("inf")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[1000, 2000])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--worker", nargs=4, metavar=("TOOL", "PATH", "REPEAT", "CELL_M"))
    args = ap.parse_args()
    if args.worker:
        tool, path, repeat, cell_m = args.worker
        print(json.dumps(worker(tool, path, int(repeat), float(cell_m))))
        return
    print(f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    work = Path(tempfile.mkdtemp(prefix="bench_cs_"))
    try:
        for n in args.sizes:
            path = work / f"cost_{n}.npy"
            np.save(path, make_cost(n))
            print(f"{n}x{n} = {n * n / 1e6:g}e6 cells")
            ours = run_worker("offroad", path, args.repeat, 2.5)
            wb = run_worker("whitebox", path, args.repeat, 2.5)
            diff = max_rel_diff(
                np.load(path.with_suffix(".offroad.npy")),
                np.load(path.with_suffix(".whitebox.npy")),
            )
            print(
                f"  offroad  {ours['seconds']:.3f} s, {ours['peak_bytes_per_cell']:.1f} B/cell (over the input)"
            )
            print(
                f"  whitebox {wb['seconds']:.3f} s, {wb['peak_bytes_per_cell']:.1f} B/cell: "
                f"offroad {wb['seconds'] / ours['seconds']:.1f}x faster; max rel diff {diff:.1e}"
            )
            unit = run_worker("offroad", path, args.repeat, 1.0)
            rc = run_grass(path, args.repeat, work)
            if rc is not None:
                diff = max_rel_diff(
                    np.load(path.with_suffix(".offroad.npy")),
                    np.load(path.with_suffix(".rcost.npy")),
                )
                print(
                    f"  r.cost   {rc['seconds']:.3f} s (whole process, peak {rc['peak_bytes_per_cell_total']:.1f} "
                    f"B/cell): offroad (1 m cells, {unit['seconds']:.3f} s) "
                    f"{rc['seconds'] / unit['seconds']:.1f}x faster; max rel diff {diff:.1e}"
                )
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()

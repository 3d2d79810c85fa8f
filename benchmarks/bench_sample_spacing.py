"""The smoothed route's sample spacing on a long route (issue #13 item 3, "Sample spacing").

Builds a large smooth synthetic DEM in a projected CRS (a GeoTIFF, default 3000 x 3000 cells of
30 m, 90 x 90 km: gentle hills, a few percent slope), plans corner to corner with `offroad plan`
and writes the GeoJSON, the CSV and the `--json` document, once with the automatic spacing and
once per `--spacing` given (`--spacing 0.1`: the fixed spacing before 0.2.0). Prints, per run,
the wall time of the command, the stage times it reports, the number of samples and each
output's size, and the machine load (`uptime`) before and after. Not a test: nothing here runs
in CI.

    python benchmarks/bench_sample_spacing.py --spacing 0.1         # 3000 x 3000, 30 m
    python benchmarks/bench_sample_spacing.py --cell-m 106          # a 450 km diagonal
    python benchmarks/bench_sample_spacing.py --size 1000 --spacing 0.1 --spacing 1
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np


def write_dem(path: Path, size: int, cell_m: float, seed: int) -> None:
    """Smooth hills: a sum of a few long-wavelength sinusoids, 0-150 m of relief, in UTM 33N."""
    import rasterio
    from rasterio.transform import from_origin

    rng = np.random.default_rng(seed)
    y, x = np.mgrid[0:size, 0:size].astype(np.float64) * cell_m
    z = np.full((size, size), 300.0)
    for _ in range(6):
        wavelength = rng.uniform(8_000.0, 30_000.0)
        angle = rng.uniform(0.0, np.pi)
        phase = rng.uniform(0.0, 2 * np.pi)
        amp = rng.uniform(5.0, 25.0)
        z += amp * np.sin(2 * np.pi * (x * np.cos(angle) + y * np.sin(angle)) / wavelength + phase)
    transform = from_origin(500_000.0, 4_600_000.0, cell_m, cell_m)
    with rasterio.open(
        path,
        "w",
        driver="GTiff",
        height=size,
        width=size,
        count=1,
        dtype="float32",
        crs="EPSG:32633",
        transform=transform,
    ) as ds:
        ds.write(z.astype(np.float32), 1)


def uptime() -> str:
    try:
        return subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()
    except OSError:
        return "uptime unavailable"


def run(dem: Path, out: Path, size: int, spacing: float | None, planner: str) -> dict[str, object]:
    """One `offroad plan` run; its wall time, stage times, sample count and output sizes."""
    tag = "auto" if spacing is None else f"{spacing:g}"
    geojson, csv, js = (
        out / f"route-{tag}.geojson",
        out / f"route-{tag}.csv",
        out / f"plan-{tag}.json",
    )
    cmd = [
        sys.executable,
        "-m",
        "offroad",
        "plan",
        str(dem),
        "--start",
        "2,2",
        "--goal",
        f"{size - 3},{size - 3}",
        "--planner",
        planner,
        "--out",
        str(geojson),
        "--csv",
        str(csv),
        "--json",
    ]
    if spacing is not None:
        cmd += ["--sample-spacing-m", f"{spacing:g}"]
    t0 = time.perf_counter()
    with open(js, "w", encoding="utf-8") as f:
        p = subprocess.run(cmd, stdout=f, stderr=subprocess.PIPE, text=True)
    wall = time.perf_counter() - t0
    if p.returncode not in (0, 3):
        raise SystemExit(f"offroad plan failed ({p.returncode}): {p.stderr}")
    doc = json.loads(js.read_text(encoding="utf-8"))
    sm = doc["path"]["smoothed"]
    return {
        "spacing": tag,
        "resolved_m": sm.get("sample_spacing_m"),
        "wall_s": wall,
        "times_ms": doc["times_ms"],
        "samples": len(sm["s"]),
        "length_km": doc["metrics"]["length_2d_m"] / 1e3,
        "feasible": doc["feasible"],
        "violations": len(doc["violations"]),
        "geojson_mb": geojson.stat().st_size / 1e6,
        "csv_mb": csv.stat().st_size / 1e6,
        "json_mb": js.stat().st_size / 1e6,
        "stderr": p.stderr.strip(),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=int, default=3000, help="cells per side (default 3000)")
    ap.add_argument("--cell-m", type=float, default=30.0, help="cell size, m (default 30)")
    ap.add_argument("--planner", default="ta-bvns", help="planner (default ta-bvns)")
    ap.add_argument(
        "--spacing",
        type=float,
        action="append",
        help="also run with this --sample-spacing-m (repeatable; 0.1 = before 0.2.0)",
    )
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument(
        "--keep", type=Path, help="write the DEM and outputs here (default: a temp dir)"
    )
    args = ap.parse_args()
    spacings: list[float | None] = [None, *(args.spacing or [])]
    with tempfile.TemporaryDirectory() as tmp:
        out = args.keep or Path(tmp)
        out.mkdir(parents=True, exist_ok=True)
        dem = out / "hills.tif"
        t0 = time.perf_counter()
        write_dem(dem, args.size, args.cell_m, args.seed)
        print(
            f"DEM {args.size} x {args.size} cells of {args.cell_m:g} m "
            f"({args.size * args.cell_m / 1e3:.0f} km a side), written in "
            f"{time.perf_counter() - t0:.1f} s; {os.cpu_count()} CPUs"
        )
        print(f"load before: {uptime()}")
        for spacing in spacings:
            r = run(dem, out, args.size, spacing, args.planner)
            t = r["times_ms"]
            assert isinstance(t, dict)
            stages = ", ".join(f"{k} {v / 1e3:.2f} s" for k, v in t.items())
            print(
                f"spacing {r['spacing']} (resolved {r['resolved_m']} m): wall {r['wall_s']:.1f} s "
                f"[{stages}]; {r['length_km']:.1f} km, {r['samples']} samples, "
                f"feasible={r['feasible']} ({r['violations']} violations); "
                f"GeoJSON {r['geojson_mb']:.2f} MB, CSV {r['csv_mb']:.2f} MB, "
                f"--json {r['json_mb']:.2f} MB, total "
                f"{r['geojson_mb'] + r['csv_mb'] + r['json_mb']:.2f} MB"  # type: ignore[operator]
            )
            if r["stderr"]:
                print(f"  stderr: {r['stderr']}")
        print(f"load after: {uptime()}")


if __name__ == "__main__":
    main()

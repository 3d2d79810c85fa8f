"""A seeded, realistic synthetic DEM of any size, written window by window as a tiled,
deflate-compressed float32 GeoTIFF (the input of `bench_tiled.py`).

The relief is fractal value noise: octaves of a hashed lattice at 4 km down to 16 m,
smoothstep-interpolated, amplitudes halving per octave (about 300 m of relief over
32 km), plus sharp ridges from the absolute value of a mid octave: hills, valleys,
steep faces and flats at 1 m cells. Every cell's height depends only on its global
(row, col) and the seed, so any window can be written independently and the file is
the same whatever the window size.

    python3 benchmarks/make_big_dem.py OUT.tif --size 32768 [--seed 0] [--cell-m 1]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

#: Lattice spacings of the octaves, metres, and their amplitudes, metres.
OCTAVES = ((4096.0, 160.0), (1024.0, 80.0), (256.0, 30.0), (64.0, 8.0), (16.0, 1.5))
#: The ridge octave (spacing, amplitude).
RIDGES = (512.0, 40.0)
WINDOW = 2048


def _hash(ix: np.ndarray, iy: np.ndarray, k: int, seed: int) -> np.ndarray:
    """Uniform [0, 1) per lattice point (a splitmix64-style integer hash)."""
    h = (ix.astype(np.uint64) * np.uint64(0x9E3779B97F4A7C15)) ^ (
        iy.astype(np.uint64) * np.uint64(0xC2B2AE3D27D4EB4F)
    )
    h ^= np.uint64((k * 0x165667B19E3779F9 + seed * 0x27D4EB2F165667C5) & 0xFFFFFFFFFFFFFFFF)
    h ^= h >> np.uint64(30)
    h *= np.uint64(0xBF58476D1CE4E5B9)
    h ^= h >> np.uint64(27)
    h *= np.uint64(0x94D049BB133111EB)
    h ^= h >> np.uint64(31)
    return (h >> np.uint64(11)).astype(np.float64) / float(1 << 53)


def _noise(x: np.ndarray, y: np.ndarray, spacing: float, k: int, seed: int) -> np.ndarray:
    """Value noise in [-1, 1) at metres (x, y) on a lattice of `spacing` metres."""
    gx, gy = x / spacing, y / spacing
    ix, iy = np.floor(gx), np.floor(gy)
    fx, fy = gx - ix, gy - iy
    sx, sy = fx * fx * (3 - 2 * fx), fy * fy * (3 - 2 * fy)
    ix, iy = ix.astype(np.int64), iy.astype(np.int64)
    v00, v10 = _hash(ix, iy, k, seed), _hash(ix + 1, iy, k, seed)
    v01, v11 = _hash(ix, iy + 1, k, seed), _hash(ix + 1, iy + 1, k, seed)
    top = v00 + sx * (v10 - v00)
    bottom = v01 + sx * (v11 - v01)
    return 2.0 * (top + sy * (bottom - top)) - 1.0


def heights(rows: slice, cols: slice, cell_m: float, seed: int) -> np.ndarray:
    """Elevations (float32) of the window `rows` x `cols`."""
    y = (np.arange(rows.start, rows.stop, dtype=np.float64)[:, None] + 0.5) * cell_m
    x = (np.arange(cols.start, cols.stop, dtype=np.float64)[None, :] + 0.5) * cell_m
    x, y = np.broadcast_to(x, (len(y), x.shape[1])), np.broadcast_to(y, (len(y), x.shape[1]))
    z = np.full(x.shape, 200.0)
    for k, (spacing, amp) in enumerate(OCTAVES):
        z += amp * _noise(x, y, spacing, k, seed)
    spacing, amp = RIDGES
    z += amp * (1.0 - np.abs(_noise(x, y, spacing, 99, seed)))
    return z.astype(np.float32)


def write(out: Path, size: int, seed: int, cell_m: float) -> None:
    import rasterio
    from affine import Affine

    profile = dict(
        driver="GTiff", height=size, width=size, count=1, dtype="float32", nodata=-9999.0,
        crs="EPSG:32633", transform=Affine(cell_m, 0.0, 300000.0, 0.0, -cell_m, 4600000.0),
        tiled=True, blockxsize=512, blockysize=512, compress="deflate", predictor=3,
        BIGTIFF="IF_SAFER",
    )  # fmt: skip
    clock = time.perf_counter()
    tmp = out.with_name(f".{out.name}.tmp")
    with rasterio.open(tmp, "w", **profile) as ds:
        from rasterio.windows import Window

        for r0 in range(0, size, WINDOW):
            for c0 in range(0, size, WINDOW):
                r1, c1 = min(r0 + WINDOW, size), min(c0 + WINDOW, size)
                ds.write(
                    heights(slice(r0, r1), slice(c0, c1), cell_m, seed),
                    1,
                    window=Window(c0, r0, c1 - c0, r1 - r0),
                )
            print(f"\r{out.name}: rows {min(r0 + WINDOW, size)}/{size}", end="", file=sys.stderr)
    tmp.replace(out)
    print(f"\n{out}: {size}x{size} in {time.perf_counter() - clock:.0f} s", file=sys.stderr)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out", type=Path)
    ap.add_argument("--size", type=int, default=32768)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--cell-m", type=float, default=1.0)
    a = ap.parse_args()
    write(a.out, a.size, a.seed, a.cell_m)


if __name__ == "__main__":
    main()

"""The coarse grid of the corridor planner: the layers file read block by block into
one per-metre rate per `factor` × `factor` block; `dilate` grows a band around the
coarse route.

A block's rate is the mean of `surface_cost·sec θ + risk_weight·P` over its passable
cells (the rate `optimal` charges, without the climb and heading terms), and the
block is blocked when fewer than half its cells are passable. The coarse route only
chooses where the fine search looks; the fine search is exact inside its corridor.
"""

from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from functools import partial

import numpy as np

from offroad.tiled.layerfile import LayerFile

__all__ = ["Coarse", "coarse_grid", "dilate"]

#: Rows and columns of fine cells read at once (rounded to whole blocks).
READ_PX = 1024
#: GDAL's block cache of each reading thread, MB (each block is read once).
COARSE_CACHE_MB = 64


@dataclass(frozen=True)
class Coarse:
    """The coarse rate raster (NaN = blocked), its factor, and the least per-metre
    rate of any passable fine cell (the lower bound's slope)."""

    rate: np.ndarray
    factor: int
    min_rate: float


def _block_rates(
    path: str, window: tuple[int, int, int, int], f: int, risk_weight: float, cache_mb: int
) -> tuple[np.ndarray, float]:
    """The coarse rates of one read window (its own file handle: one per thread) and the
    least surface cost of its passable cells."""
    r0, r1, c0, c1 = window
    names: tuple[str, ...] = ("theta", "impassable", "surface_cost")
    if risk_weight != 0:  # the potential only when it is weighed
        names += ("potential",)
    with LayerFile(path, cache_mb=cache_mb) as layers:
        a = layers.read((r0, r1), (c0, c1), names)
    ok = (a["impassable"] == 0) & np.isfinite(a["surface_cost"]) & np.isfinite(a["theta"])
    with np.errstate(invalid="ignore"):
        rate = a["surface_cost"] / np.cos(a["theta"])
        if risk_weight != 0:
            rate = rate + risk_weight * a["potential"]
    rate = np.where(ok, rate, np.nan)
    least = float(np.nanmin(np.where(ok, a["surface_cost"], np.nan))) if ok.any() else np.inf
    h, w = -(-(r1 - r0) // f) * f, -(-(c1 - c0) // f) * f
    padded = np.full((h, w), np.nan)
    padded[: r1 - r0, : c1 - c0] = rate
    blocks = padded.reshape(h // f, f, w // f, f)
    passable = np.isfinite(blocks).sum(axis=(1, 3))
    with np.errstate(invalid="ignore"):
        mean = np.nansum(blocks, axis=(1, 3)) / np.maximum(passable, 1)
    total = np.minimum(f, (r1 - r0) - np.arange(h // f)[:, None] * f) * np.minimum(
        f, (c1 - c0) - np.arange(w // f)[None, :] * f
    )
    mean[2 * passable < total] = np.nan
    return mean, least


def coarse_grid(
    layers: LayerFile, factor: int, risk_weight: float, threads: int | None = None
) -> Coarse:
    """Reads `layers` block by block into the coarse rate raster, the blocks on
    `threads` threads (default: the cores; GDAL decodes without the GIL)."""
    rows, cols = layers.shape
    f = int(factor)
    out = np.full((-(-rows // f), -(-cols // f)), np.nan)
    step = max(f, (READ_PX // f) * f)
    windows = [
        (r0, min(r0 + step, rows), c0, min(c0 + step, cols))
        for r0 in range(0, rows, step)
        for c0 in range(0, cols, step)
    ]
    n = max(1, threads if threads is not None else (os.cpu_count() or 1))
    path = str(layers.path)
    min_rate = np.inf
    with ThreadPoolExecutor(max_workers=n) as pool:
        work = partial(_block_rates, f=f, risk_weight=risk_weight, cache_mb=COARSE_CACHE_MB)
        for (r0, _, c0, _), (mean, least) in zip(
            windows, pool.map(lambda w: work(path, w), windows), strict=True
        ):
            out[r0 // f : r0 // f + mean.shape[0], c0 // f : c0 // f + mean.shape[1]] = mean
            min_rate = min(min_rate, least)
    return Coarse(out, f, float(min_rate) if np.isfinite(min_rate) else 0.0)


def dilate(mask: np.ndarray, width: int) -> np.ndarray:
    """`mask` grown by `width` cells in every direction (8-neighbourhood)."""
    out = mask.copy()
    for _ in range(width):
        grown = out.copy()
        grown[1:, :] |= out[:-1, :]
        grown[:-1, :] |= out[1:, :]
        grown[:, 1:] |= grown[:, :-1].copy()
        grown[:, :-1] |= grown[:, 1:].copy()
        out = grown
    return out

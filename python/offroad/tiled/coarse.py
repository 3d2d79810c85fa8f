"""The coarse grid of the corridor planner: the layers file read block by block into
one per-metre rate per `factor` × `factor` block; `dilate` grows a band around the
coarse route.

A block's rate is the mean of `surface_cost·sec θ + risk_weight·P` over its passable
cells (the rate `optimal` charges, without the climb and heading terms), and the
block is blocked when fewer than half its cells are passable. The coarse route only
chooses where the fine search looks; the fine search is exact inside its corridor.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from offroad.tiled.layerfile import LayerFile

__all__ = ["Coarse", "coarse_grid", "dilate"]

#: Rows and columns of fine cells read at once (rounded to whole blocks).
READ_PX = 1024


@dataclass(frozen=True)
class Coarse:
    """The coarse rate raster (NaN = blocked), its factor, and the least per-metre
    rate of any passable fine cell (the lower bound's slope)."""

    rate: np.ndarray
    factor: int
    min_rate: float


def coarse_grid(layers: LayerFile, factor: int, risk_weight: float) -> Coarse:
    """Reads `layers` block by block into the coarse rate raster."""
    rows, cols = layers.shape
    f = int(factor)
    out = np.full((-(-rows // f), -(-cols // f)), np.nan)
    step = max(f, (READ_PX // f) * f)
    min_rate = np.inf
    # The potential only when it is weighed.
    names: tuple[str, ...] = ("theta", "impassable", "surface_cost")
    if risk_weight != 0:
        names += ("potential",)
    for r0 in range(0, rows, step):
        for c0 in range(0, cols, step):
            r1, c1 = min(r0 + step, rows), min(c0 + step, cols)
            a = layers.read((r0, r1), (c0, c1), names)
            ok = (a["impassable"] == 0) & np.isfinite(a["surface_cost"]) & np.isfinite(a["theta"])
            with np.errstate(invalid="ignore"):
                rate = a["surface_cost"] / np.cos(a["theta"])
                if risk_weight != 0:
                    rate = rate + risk_weight * a["potential"]
            rate = np.where(ok, rate, np.nan)
            if ok.any():
                min_rate = min(min_rate, float(np.nanmin(np.where(ok, a["surface_cost"], np.nan))))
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
            out[r0 // f : r0 // f + h // f, c0 // f : c0 // f + w // f] = mean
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

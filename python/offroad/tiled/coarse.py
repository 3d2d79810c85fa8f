"""The coarse grid of the corridor planner: one per-metre rate per `factor` × `factor`
block of the layers; `dilate` grows a band around the coarse route.

A block's rate is the mean of `surface_cost·sec θ + risk_weight·P` over its passable
cells (the rate `optimal` charges, without the climb and heading terms), and the
block is blocked when fewer than half its cells are passable. The coarse route only
chooses where the fine search looks; the fine search is exact inside its corridor.

The rates come from per-block sums (:class:`CoarseSums`: Σ `surface_cost·sec θ`,
Σ `P` and the passable count, so any `risk_weight` is one division).
:func:`offroad.tiled.build_layers` accumulates them as it writes the tiles and saves
them beside the layers file (:func:`sidecar_path`, ``<layers>.coarse.npz``, tied to
the file by its ``offroad_build_id`` tag); without a matching sidecar (a file from an
older build, another `coarse_factor`) :func:`coarse_grid` reads the layers block by
block instead.
"""

from __future__ import annotations

import math
import os
import zipfile
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np

from offroad._atomic import atomic_path
from offroad.tiled.layerfile import LayerFile

__all__ = [
    "SIDECAR_SUFFIX",
    "Coarse",
    "CoarseSums",
    "coarse_grid",
    "coarse_sums",
    "default_factor",
    "dilate",
    "sidecar_path",
]

#: Rows and columns of fine cells read at once (rounded to whole blocks).
READ_PX = 1024
#: GDAL's block cache of each reading thread, MB (each block is read once).
COARSE_CACHE_MB = 64
#: The suffix of the coarse sums saved beside a layers file.
SIDECAR_SUFFIX = ".coarse.npz"
#: The coarse grid's target size, cells (the default factor keeps it about this).
COARSE_CELLS = 1e6


def default_factor(shape: tuple[int, int]) -> int:
    """The corridor's default coarse factor: blocks of about ``rows·cols / 10⁶`` cells,
    at least 2 on a side.

    >>> default_factor((4096, 4096)), default_factor((32768, 32768)), default_factor((50, 60))
    (5, 33, 2)
    """
    rows, cols = shape
    return max(2, math.ceil(math.sqrt(rows * cols / COARSE_CELLS)))


def sidecar_path(layers_path: str | os.PathLike[str]) -> Path:
    """Where the coarse sums of a layers file are saved: ``<layers>.coarse.npz``."""
    return Path(str(layers_path) + SIDECAR_SUFFIX)


@dataclass(frozen=True)
class Coarse:
    """The coarse rate raster (NaN = blocked), its factor, and the least per-metre
    rate of any passable fine cell (the lower bound's slope)."""

    rate: np.ndarray
    factor: int
    min_rate: float


@dataclass(frozen=True)
class _Part:
    """The sums of one window's blocks: their first block row and column, and the
    least surface cost of its passable cells."""

    block_row: int
    block_col: int
    rate: np.ndarray
    potential: np.ndarray | None
    passable: np.ndarray
    least: float


def _window_sums(
    r0: int,
    c0: int,
    f: int,
    theta: np.ndarray,
    impassable: np.ndarray,
    surface_cost: np.ndarray,
    potential: np.ndarray | None,
) -> _Part:
    """Per-block sums of the window whose top-left cell is ``(r0, c0)``: blocks the
    window covers partly get its part (the other windows add theirs)."""
    ok = (impassable == 0) & np.isfinite(surface_cost) & np.isfinite(theta)
    with np.errstate(invalid="ignore", over="ignore"):
        rate = np.where(ok, surface_cost / np.cos(theta), 0.0)
        pot = None if potential is None else np.where(ok, potential, 0.0)
    h, w = ok.shape
    br = (r0 + np.arange(h)) // f
    bc = (c0 + np.arange(w)) // f
    rs = np.flatnonzero(np.diff(br, prepend=-1))
    cs = np.flatnonzero(np.diff(bc, prepend=-1))

    def blocks(a: np.ndarray) -> np.ndarray:
        return np.add.reduceat(np.add.reduceat(a, rs, axis=0), cs, axis=1)

    least = float(surface_cost[ok].min()) if ok.any() else math.inf
    return _Part(
        int(br[0]),
        int(bc[0]),
        blocks(rate),
        None if pot is None else blocks(pot),
        blocks(ok.astype(np.int64)),
        least,
    )


@dataclass
class CoarseSums:
    """Per-block sums over the passable cells of a `shape` map in `factor` × `factor`
    blocks: Σ `surface_cost·sec θ` (`rate_sum`), Σ `P` (`potential_sum`, None when not
    gathered) and the passable count, and the least passable surface cost."""

    shape: tuple[int, int]
    factor: int
    rate_sum: np.ndarray = field(repr=False)
    potential_sum: np.ndarray | None = field(repr=False)
    passable: np.ndarray = field(repr=False)
    least: float = math.inf

    @classmethod
    def empty(cls, shape: tuple[int, int], factor: int, potential: bool = True) -> CoarseSums:
        """Zero sums for a map of `shape` (with the potential's when `potential`)."""
        rows, cols = shape
        nb = (-(-rows // factor), -(-cols // factor))
        return cls(
            (int(rows), int(cols)),
            int(factor),
            np.zeros(nb),
            np.zeros(nb) if potential else None,
            np.zeros(nb, dtype=np.int64),
        )

    def add(
        self,
        r0: int,
        c0: int,
        theta: np.ndarray,
        impassable: np.ndarray,
        surface_cost: np.ndarray,
        potential: np.ndarray | None = None,
    ) -> None:
        """Adds the window of layers whose top-left cell is ``(r0, c0)`` (each cell
        of the map must be added once)."""
        gather = potential if self.potential_sum is not None else None
        self._merge(_window_sums(r0, c0, self.factor, theta, impassable, surface_cost, gather))

    def _merge(self, part: _Part) -> None:
        h, w = part.passable.shape
        at = np.s_[part.block_row : part.block_row + h, part.block_col : part.block_col + w]
        self.rate_sum[at] += part.rate
        self.passable[at] += part.passable
        if self.potential_sum is not None and part.potential is not None:
            self.potential_sum[at] += part.potential
        self.least = min(self.least, part.least)

    def coarse(self, risk_weight: float) -> Coarse:
        """The coarse rates for `risk_weight` (the potential's sums are needed unless it
        is 0)."""
        rows, cols = self.shape
        f = self.factor
        total = np.minimum(f, rows - np.arange(self.passable.shape[0])[:, None] * f) * np.minimum(
            f, cols - np.arange(self.passable.shape[1])[None, :] * f
        )
        num = self.rate_sum
        if risk_weight != 0:
            if self.potential_sum is None:
                raise ValueError("these coarse sums hold no potential")
            num = num + risk_weight * self.potential_sum
        mean = num / np.maximum(self.passable, 1)
        mean[2 * self.passable < total] = np.nan
        least = float(self.least) if math.isfinite(self.least) else 0.0
        return Coarse(mean, f, least)

    def save(self, path: str | os.PathLike[str], build_id: str) -> Path:
        """Writes the sums (atomically) for the layers file whose build id is `build_id`."""
        p = Path(path)
        with atomic_path(p) as tmp, tmp.open("wb") as fh:
            arrays: dict[str, Any] = {
                "build_id": np.array(build_id),
                "shape": np.array(self.shape, dtype=np.int64),
                "factor": np.array(self.factor, dtype=np.int64),
                "rate_sum": self.rate_sum,
                "passable": self.passable,
                "least": np.array(self.least),
            }
            if self.potential_sum is not None:
                arrays["potential_sum"] = self.potential_sum
            np.savez(fh, **arrays)
        return p

    @classmethod
    def load(
        cls, path: str | os.PathLike[str], build_id: str | None, shape: tuple[int, int]
    ) -> CoarseSums | None:
        """The sums saved at `path` for the layers file of `build_id` and `shape`, or
        None when there are none, they belong to another build, or they do not read."""
        p = Path(path)
        if build_id is None or not p.is_file():
            return None
        try:
            with np.load(p, allow_pickle=False) as z:
                if str(z["build_id"]) != build_id or tuple(z["shape"]) != tuple(shape):
                    return None
                sums = cls(
                    (int(shape[0]), int(shape[1])),
                    int(z["factor"]),
                    np.asarray(z["rate_sum"], dtype=np.float64),
                    np.asarray(z["potential_sum"]) if "potential_sum" in z.files else None,
                    np.asarray(z["passable"], dtype=np.int64),
                    float(z["least"]),
                )
        except (OSError, KeyError, ValueError, zipfile.BadZipFile):
            return None
        nb = (-(-shape[0] // sums.factor), -(-shape[1] // sums.factor))
        arrays = [sums.rate_sum, sums.passable] + (
            [] if sums.potential_sum is None else [sums.potential_sum]
        )
        return sums if all(a.shape == nb for a in arrays) else None


def _read_sums(
    path: str, window: tuple[int, int, int, int], f: int, potential: bool, cache_mb: int
) -> _Part:
    """The sums of one read window (its own file handle: one per thread)."""
    r0, r1, c0, c1 = window
    names: tuple[str, ...] = ("theta", "impassable", "surface_cost")
    if potential:
        names += ("potential",)
    with LayerFile(path, cache_mb=cache_mb) as layers:
        a = layers.read((r0, r1), (c0, c1), names)
    imp = np.where(np.isnan(a["impassable"]), 1.0, a["impassable"])
    return _window_sums(r0, c0, f, a["theta"], imp, a["surface_cost"], a.get("potential"))


def coarse_sums(
    layers: LayerFile, factor: int, potential: bool = True, threads: int | None = None
) -> CoarseSums:
    """Reads `layers` block by block into coarse sums (the potential's too when
    `potential`), the windows on `threads` threads (default: the cores; GDAL decodes
    without the GIL)."""
    rows, cols = layers.shape
    f = int(factor)
    sums = CoarseSums.empty((rows, cols), f, potential=potential)
    step = max(f, (READ_PX // f) * f)
    windows = [
        (r0, min(r0 + step, rows), c0, min(c0 + step, cols))
        for r0 in range(0, rows, step)
        for c0 in range(0, cols, step)
    ]
    n = max(1, threads if threads is not None else (os.cpu_count() or 1))
    path = str(layers.path)
    work = partial(_read_sums, f=f, potential=potential, cache_mb=COARSE_CACHE_MB)
    with ThreadPoolExecutor(max_workers=n) as pool:
        for part in pool.map(lambda w: work(path, w), windows):
            sums._merge(part)
    return sums


def coarse_grid(
    layers: LayerFile, factor: int, risk_weight: float, threads: int | None = None
) -> Coarse:
    """The coarse rate raster of `layers` for `risk_weight`, read block by block
    (:func:`coarse_sums`; the potential only when it is weighed)."""
    return coarse_sums(layers, factor, risk_weight != 0, threads).coarse(risk_weight)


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

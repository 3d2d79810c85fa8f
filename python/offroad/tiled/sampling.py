"""The sampled rolling resistance of a tile, cell for cell the whole map's.

Without a given ``f_r`` the core draws one ``SplitMix64(seed)`` stream over the cells
in row-major order (``terrain/surface.rs``, D3): the value of a cell depends on its
index in the *whole* map, the one global quantity of the layers. A tile given to
:class:`~offroad.Terrain` would restart the stream at its own first cell, so the tiled
build draws ``f_r`` here, at each cell's index of the whole map, and passes it to
``Terrain`` as ``rolling_resistance``. SplitMix64's state advances by a fixed increment,
so the ``i``-th output is computed directly from ``i`` (``SplitMix64::skip``), with the
same 64-bit integer and floating-point operations as the core: bit-identical.

>>> import numpy as np
>>> hex(int(splitmix64(0, np.array([0], dtype=np.uint64))[0]))  # the core's reference value
'0xe220a8397b1dcdaf'
"""

from __future__ import annotations

import numpy as np

from offroad.config import OBSTACLE_CODE, WATER_CODE, CostParams

__all__ = ["class_ranges", "rolling_resistance_at", "splitmix64", "uniform_at"]

_GAMMA = np.uint64(0x9E37_79B9_7F4A_7C15)
_MIX1 = np.uint64(0xBF58_476D_1CE4_E5B9)
_MIX2 = np.uint64(0x94D0_49BB_1331_11EB)
#: ``1 / 2**53``: a 53-bit integer times this is a float in [0, 1), exactly.
_UNIT = 1.0 / float(1 << 53)


def splitmix64(seed: int, index: np.ndarray) -> np.ndarray:
    """The output of ``SplitMix64(seed)`` after skipping ``index`` outputs (uint64 array).

    Array arithmetic on uint64 wraps modulo 2**64 like the core's ``wrapping_*``.
    """
    i = np.asarray(index, dtype=np.uint64)
    z = np.uint64(seed) + (i + np.uint64(1)) * _GAMMA
    z = (z ^ (z >> np.uint64(30))) * _MIX1
    z = (z ^ (z >> np.uint64(27))) * _MIX2
    return np.asarray(z ^ (z >> np.uint64(31)))


def uniform_at(seed: int, index: np.ndarray) -> np.ndarray:
    """``SplitMix64::next_f64`` at ``index``: ``(bits >> 11) · 2⁻⁵³``, in [0, 1)."""
    return (splitmix64(seed, index) >> np.uint64(11)).astype(np.float64) * _UNIT


def class_ranges(params: CostParams) -> tuple[np.ndarray, np.ndarray]:
    """``(fr_min, fr_max)`` indexed by surface code (256 entries; NaN for water,
    obstacle and codes outside the table)."""
    lo = np.full(256, np.nan)
    hi = np.full(256, np.nan)
    for s in params.surfaces:
        if s.code not in (WATER_CODE, OBSTACLE_CODE):
            lo[s.code], hi[s.code] = s.fr_min, s.fr_max
    return lo, hi


def _codes(surface: np.ndarray | None, shape: tuple[int, int], params: CostParams) -> np.ndarray:
    """Surface codes as table indices; a value that is no code (Terrain refuses it with
    its own error) reads as a code outside the table."""
    if surface is None:
        return np.full(shape, params.default_surface, dtype=np.intp)
    s = np.asarray(surface)
    if np.issubdtype(s.dtype, np.integer):
        ok = (s >= 0) & (s <= 255)
    else:
        with np.errstate(invalid="ignore"):
            ok = np.isfinite(s) & (s == np.round(s)) & (s >= 0) & (s <= 255)
    return np.where(ok, s, WATER_CODE).astype(np.intp)


def rolling_resistance_at(
    rows: slice,
    cols: slice,
    map_cols: int,
    surface: np.ndarray | None,
    params: CostParams,
    seed: int,
) -> np.ndarray:
    """The core's sampled ``f_r`` of the cells ``[rows, cols]`` of a map ``map_cols``
    wide: ``fr_min + u·(fr_max − fr_min)`` of each cell's class, ``u`` drawn at the
    cell's row-major index ``r·map_cols + c``; NaN on water and obstacle codes."""
    r = np.arange(rows.start, rows.stop, dtype=np.uint64)
    c = np.arange(cols.start, cols.stop, dtype=np.uint64)
    index = r[:, None] * np.uint64(map_cols) + c[None, :]
    u = uniform_at(seed, index)
    lo, hi = class_ranges(params)
    code = _codes(surface, index.shape, params)
    lo_c, hi_c = lo[code], hi[code]
    return np.asarray(lo_c + u * (hi_c - lo_c))

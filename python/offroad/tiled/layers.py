"""Every layer of a DEM, tile by tile: :func:`dask.array.map_overlap` hands each tile,
padded with the :mod:`~offroad.tiled.halo` of its neighbours, to :class:`offroad.Terrain`
(the Rust core), and keeps the tile's own cells.

The result is one dask array of :data:`LAYER_DTYPE`, a structured dtype with one field
per layer of :data:`offroad.LAYER_NAMES`, so the core runs once per tile for all twelve.

The map's edge is the whole map's edge: ``boundary="none"`` pads nothing beyond the
map, so a tile on the edge reaches the edge as the whole DEM does (border replication
of the slope window, in-map cells only for σ and roughness, no hazard outside the map
for the potential). Tiles smaller than the halo are merged by dask into tiles at least
as large (``ensure_minimum_chunksize``): the halo must come from the next tile only.
"""

from __future__ import annotations

import re
import warnings
from functools import partial
from typing import Any

import dask.array as da
import numpy as np

from offroad.config import CostParams
from offroad.dem import Dem
from offroad.fit import FitWarning
from offroad.terrain import LAYER_NAMES, Terrain
from offroad.tiled.halo import Halo, halo_cells
from offroad.tiled.sampling import class_ranges, rolling_resistance_at

__all__ = ["LAYER_DTYPE", "layer_array", "tile_layers"]

_BOOL_LAYERS = frozenset({"impassable", "undulating"})
#: One field per layer, with the type the core gives it.
LAYER_DTYPE = np.dtype(
    [
        (n, np.bool_ if n in _BOOL_LAYERS else np.uint8 if n == "surface" else np.float64)
        for n in LAYER_NAMES
    ]
)
#: The optional inputs a tile may carry, in the order map_overlap passes them.
_INPUTS = ("surface", "rolling_resistance", "obstacles")


def _quiet_tile_fit_warnings() -> None:
    """FitWarnings judge a map's statistics (the fraction of undulating cells), which a
    tile does not have: the ones of a tile's Terrain are not the map's. ``Terrain``
    attributes them to its caller (stacklevel 3), this module, so a filter on this
    module alone silences them without touching any other warning. (A filter, not
    ``catch_warnings``, which is not thread-safe.)"""
    module = re.escape(__name__) + r"\Z"
    for f in warnings.filters:
        if f[0] == "ignore" and f[2] is FitWarning and f[3] is not None:
            if f[3].pattern == module:
                return
    warnings.filterwarnings("ignore", category=FitWarning, module=module)


def _strip_row(params: CostParams) -> float:
    """An elevation that is no hazard: not below the water level (on a flat row it is
    passable, its slope 0 and its undulation measure 0 ≤ T)."""
    return 0.0 if params.water_level_m is None else float(params.water_level_m)


def tile_layers(
    elevation: np.ndarray,
    *inputs: np.ndarray,
    present: tuple[str, ...],
    cell_size_m: tuple[float, float],
    params: CostParams,
    seed: int,
) -> np.ndarray:
    """The layers of one padded tile (a block of :data:`LAYER_DTYPE`).

    ``inputs`` are the padded blocks of the ``present`` optional inputs (always
    ``rolling_resistance``, sampled at the whole map's indices when not given).

    A padded tile with no finite elevation (a nodata lake wider than the tile) is one
    the core refuses as a DEM; its layers are still defined, and the same: every cell
    is nodata, so every layer but the potential is the cell's own, and the potential
    needs the hazards around it. It gets one extra row of flat passable ground, which
    is no hazard (the core counts no hazard outside the map either), and that row is
    dropped.
    """
    # Blocks that crossed a process boundary may come back unaligned (C-contiguous, but
    # not aligned to their type): the core reads only aligned C-contiguous arrays.
    named: dict[str, Any] = {
        k: np.require(a, requirements=("C_CONTIGUOUS", "ALIGNED"))
        for k, a in zip(present, inputs, strict=True)
    }
    z = np.asarray(elevation, dtype=np.float64)
    rows = z.shape[0]
    surface, fr, obstacles = (named.get(k) for k in _INPUTS)
    if z.size and np.isnan(z).all():
        z = np.vstack([z, np.full((1, z.shape[1]), _strip_row(params))])
        lo, _ = class_ranges(params)
        code = params.default_surface
        if surface is not None:
            surface = np.vstack([np.asarray(surface), np.full((1, z.shape[1]), code)])
        if fr is not None:
            fr = np.vstack([np.asarray(fr), np.full((1, z.shape[1]), lo[code])])
        if obstacles is not None:
            obstacles = np.vstack([np.asarray(obstacles), np.zeros((1, z.shape[1]), bool)])
    _quiet_tile_fit_warnings()
    terrain = Terrain(
        Dem(z, cell_size_m=cell_size_m),
        surface=surface,
        rolling_resistance=fr,
        obstacles=obstacles,
        params=params,
        seed=seed,
    )
    out = np.empty((rows, z.shape[1]), dtype=LAYER_DTYPE)
    for name in LAYER_NAMES:
        out[name] = terrain.layer(name)[:rows]
    return out


def _sample_block(
    carrier: np.ndarray,
    *surface: np.ndarray,
    map_cols: int,
    params: CostParams,
    seed: int,
    block_info: dict[Any, Any] | None = None,
) -> np.ndarray:
    """The sampled ``f_r`` of one (unpadded) block, at its cells' whole-map indices."""
    assert block_info is not None
    (r0, r1), (c0, c1) = block_info[None]["array-location"]
    codes = surface[0] if surface else None
    return rolling_resistance_at(slice(r0, r1), slice(c0, c1), map_cols, codes, params, seed)


def layer_array(
    elevation: da.Array,
    *,
    cell_size_m: tuple[float, float],
    params: CostParams,
    seed: int,
    surface: da.Array | None = None,
    rolling_resistance: da.Array | None = None,
    obstacles: da.Array | None = None,
) -> tuple[da.Array, Halo]:
    """The lazy layers of a DEM (a dask array of :data:`LAYER_DTYPE` with the DEM's
    shape) and the halo its tiles share. Optional inputs must have the DEM's shape;
    they are chunked like it."""
    halo = halo_cells(cell_size_m, params)
    like = elevation.chunks

    def aligned(a: da.Array | None) -> da.Array | None:
        return None if a is None else a.rechunk(like)

    surface, rolling_resistance, obstacles = (
        aligned(a) for a in (surface, rolling_resistance, obstacles)
    )
    if rolling_resistance is None:
        carriers = [elevation] if surface is None else [elevation, surface]
        rolling_resistance = da.map_blocks(
            partial(_sample_block, map_cols=elevation.shape[1], params=params, seed=seed),
            *carriers,
            dtype=np.float64,
            meta=np.empty((0, 0)),
        )
    given = {"surface": surface, "rolling_resistance": rolling_resistance, "obstacles": obstacles}
    present = tuple(k for k in _INPUTS if given[k] is not None)
    func = partial(tile_layers, present=present, cell_size_m=cell_size_m, params=params, seed=seed)
    layers = da.map_overlap(
        func,
        elevation,
        *(given[k] for k in present),
        depth=halo.depth(),
        boundary="none",
        trim=True,
        dtype=LAYER_DTYPE,
        meta=np.empty((0, 0), dtype=LAYER_DTYPE),
    )
    return layers, halo

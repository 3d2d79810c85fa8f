"""``offroad.tiled.build_layers``: every terrain layer of a DEM on disk, tile by tile,
into one GeoTIFF (docs/tiled.md)."""

from __future__ import annotations

import dataclasses
import json
import os
import time
import uuid
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import dask.array as da
import distributed
import numpy as np

from offroad import _core
from offroad._atomic import atomic_path
from offroad.config import CostParams
from offroad.errors import InvalidInputError, InvalidParameterError, UnknownNameError
from offroad.terrain import LAYER_NAMES
from offroad.tiled.coarse import CoarseSums, default_factor, sidecar_path
from offroad.tiled.halo import Halo
from offroad.tiled.layers import _quiet_tile_fit_warnings, layer_array
from offroad.tiled.run import run_distributed, run_threaded
from offroad.tiled.source import Grid, open_companion, open_grid, read_array
from offroad.tiled.writer import LayerWriter, block_side

__all__ = ["TERRAIN_OPTIONS", "TiledLayers", "build_layers"]

#: The keyword options of :func:`build_layers`, as for :class:`offroad.Terrain`.
TERRAIN_OPTIONS = ("params", "seed", "surface", "rolling_resistance", "obstacles", "cell_size_m")


@dataclass(frozen=True)
class TiledLayers:
    """What :func:`build_layers` wrote."""

    #: The layers GeoTIFF.
    path: Path
    #: ``(rows, cols)`` of the DEM.
    shape: tuple[int, int]
    #: The tiles' rows and columns (dask's chunks: tiles below the halo are merged).
    chunks: tuple[tuple[int, ...], tuple[int, ...]]
    #: Cells each tile borrows from its neighbours.
    halo: Halo
    #: ``(dx, dy)`` in metres.
    cell_size_m: tuple[float, float]
    #: Wall time of the build, seconds.
    seconds: float
    #: The coarse sums saved beside the layers for the corridor planner
    #: (``<out>.coarse.npz``; None when they could not be written).
    coarse_path: Path | None = None

    @property
    def tiles(self) -> int:
        """Number of tiles."""
        return len(self.chunks[0]) * len(self.chunks[1])


#: GDAL's block cache during a build (rasterio hands an integer to GDAL as bytes).
GDAL_CACHE_BYTES = 256 * 2**20


def _tile_px(value: object) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer):
        raise InvalidParameterError(f"tile_px must be an integer >= 1, got {value!r}")
    if value < 1:
        raise InvalidParameterError(f"tile_px must be an integer >= 1, got {value}")
    return int(value)


def _seed(value: object) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer):
        raise InvalidInputError(f"seed must be an integer in [0, 2**64), got {value!r}")
    if not 0 <= int(value) < 2**64:
        raise InvalidInputError(f"seed must be an integer in [0, 2**64), got {value!r}")
    return int(value)


def _same_file(a: Path, b: Path) -> bool:
    if a.resolve() == b.resolve():
        return True
    try:
        return a.exists() and b.exists() and os.path.samefile(a, b)
    except OSError:
        return False


def _input(name: str, value: object, grid: Grid, chunks: tuple[int, int]) -> da.Array:
    """An optional input as a dask array of the DEM's shape: a raster on the DEM's grid
    (read by windows; an obstacle raster is blocked where non-zero, nodata included, as
    on the command line), a dask array, or an array."""
    if isinstance(value, str | os.PathLike):
        raster = read_array(open_companion(value, grid, name.replace("_", " ")), chunks)
        return raster != 0 if name == "obstacles" else raster
    a = value if isinstance(value, da.Array) else da.from_array(np.asarray(value), chunks=chunks)
    if a.shape != grid.shape:
        raise InvalidInputError(f"{name} has shape {a.shape} but the DEM has shape {grid.shape}")
    return a


def _tags(params: CostParams, seed: int, grid: Grid, halo: Halo, build_id: str) -> dict[str, str]:
    dx, dy = grid.cell_size_m
    return {
        "offroad_build_id": build_id,
        "offroad_version": str(_core.__version__),
        "offroad_layers": ",".join(LAYER_NAMES),
        "offroad_cell_size_m": f"{dx!r},{dy!r}",
        "offroad_cost_params": json.dumps(dataclasses.asdict(params)),
        "offroad_seed": str(seed),
        "offroad_halo_cells": f"{halo.rows},{halo.cols}",
    }


def build_layers(
    dem_path: str | os.PathLike[str],
    out_path: str | os.PathLike[str],
    tile_px: int = 2048,
    client: distributed.Client | None = None,
    progress: bool = True,
    **terrain_options: Any,
) -> TiledLayers:
    """Builds every layer of the DEM at ``dem_path`` tile by tile and writes them to
    ``out_path``, one GeoTIFF band per layer of :data:`offroad.LAYER_NAMES`.

    The DEM is read by windows (GeoTIFF, COG, VRT: any raster GDAL opens; band 1, as
    :func:`offroad.load_dem` reads it); each tile of ``tile_px`` cells, padded with the
    halo of :func:`offroad.tiled.halo.halo_cells`, goes through :class:`offroad.Terrain`;
    the layers equal those of ``Terrain`` on the whole DEM (masks identical, values to
    rounding) for every tile size. Memory holds a few padded tiles per worker thread,
    never the whole raster. The file appears only when complete (written to a temporary
    file beside it, then renamed): an error or Ctrl-C leaves no partial output.

    Args:
        dem_path: the DEM raster.
        out_path: the layers GeoTIFF to write (replaced if it exists).
        tile_px: tile side in cells (tiles smaller than the halo are merged by dask).
        client: a :class:`dask.distributed.Client` to compute on; None = this machine's
            threads.
        progress: draw a progress bar on stderr when it is a terminal.
        **terrain_options: ``params`` (:class:`offroad.CostParams`), ``seed``,
            ``surface``, ``rolling_resistance``, ``obstacles`` (each an array or dask
            array of the DEM's shape, or the path of a raster on the DEM's grid; an
            obstacle raster blocks its non-zero cells), ``cell_size_m`` (for a raster
            without georeferencing), as for :class:`offroad.Terrain` and
            :func:`offroad.load_dem`.

    Returns:
        What was written: the path, the tiles, the halo, the wall time.

    Raises:
        InvalidParameterError: ``tile_px`` is not an integer >= 1.
        UnknownNameError: an unknown terrain option.
        InvalidInputError: a missing or unreadable DEM or companion raster, ``out_path``
            naming an input, an all-nodata DEM, or any input ``Terrain`` refuses.
    """
    t0 = time.perf_counter()
    tile = _tile_px(tile_px)
    unknown = sorted(set(terrain_options) - set(TERRAIN_OPTIONS))
    if unknown:
        raise UnknownNameError(
            f"unknown terrain option(s) {', '.join(unknown)}; choose from: "
            + ", ".join(TERRAIN_OPTIONS)
        )
    params = terrain_options.get("params") or CostParams()
    if not isinstance(params, CostParams):
        raise InvalidInputError(
            f"params must be an offroad.CostParams, got {type(params).__name__}"
        )
    seed = _seed(terrain_options.get("seed", 0))
    if client is not None and not isinstance(client, distributed.Client):
        raise InvalidInputError(
            f"client must be a dask.distributed.Client or None, got {type(client).__name__}"
        )
    grid = open_grid(dem_path, terrain_options.get("cell_size_m"))
    out = Path(out_path)
    inputs = [Path(dem_path)] + [
        Path(v)
        for k in ("surface", "rolling_resistance", "obstacles")
        if isinstance(v := terrain_options.get(k), str | os.PathLike)
    ]
    for p in inputs:
        if _same_file(out, p):
            raise InvalidInputError(f"{out}: the output would overwrite the input {p}")
    if out.is_dir():
        raise InvalidInputError(f"{out}: is a directory; give the path of the GeoTIFF to write")
    chunks = (tile, tile)
    extra = {
        k: _input(k, terrain_options[k], grid, chunks)
        for k in ("surface", "rolling_resistance", "obstacles")
        if terrain_options.get(k) is not None
    }
    layers, halo = layer_array(
        read_array(grid, chunks), cell_size_m=grid.cell_size_m, params=params, seed=seed, **extra
    )
    _quiet_tile_fit_warnings()
    import rasterio

    # GDAL's block cache (5 % of RAM by default, global to the process) is bounded for
    # the build: window reads and whole-block writes keep it small (<= 7 MB measured on
    # 8192²), but nothing else should fill it. (The peak that grew with the map was
    # dask's ordering of one whole-map graph, fixed by the batches of `run_threaded`.)
    build_id = uuid.uuid4().hex
    sums = CoarseSums.empty(grid.shape, default_factor(grid.shape))
    tags = _tags(params, seed, grid, halo, build_id)
    with rasterio.Env(GDAL_CACHEMAX=GDAL_CACHE_BYTES), atomic_path(out) as tmp:
        block = block_side(layers.chunks)
        with LayerWriter(tmp, grid, block=block, tags=tags, coarse=sums) as writer:
            if client is None:
                run_threaded(layers, writer, progress=progress)
            else:
                run_distributed(layers, writer, client, progress=progress)
        if writer.finite_elevation == 0:
            raise InvalidInputError(f"{dem_path}: elevation is all NaN (nodata everywhere)")
    coarse_path: Path | None = sidecar_path(out)
    try:
        sums.save(sidecar_path(out), build_id)
    except OSError as exc:  # the layers are complete; the planner reads them instead
        warnings.warn(
            f"{sidecar_path(out)}: the coarse sums were not written ({exc}); the corridor "
            "planner will read the layers for its coarse grid",
            stacklevel=2,
        )
        coarse_path = None
    return TiledLayers(
        path=out,
        shape=grid.shape,
        chunks=layers.chunks,
        halo=halo,
        cell_size_m=grid.cell_size_m,
        seconds=time.perf_counter() - t0,
        coarse_path=coarse_path,
    )

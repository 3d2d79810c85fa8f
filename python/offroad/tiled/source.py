"""Rasters read by windows: the DEM's grid from its metadata alone, and a dask array
whose blocks rasterio reads window by window (GeoTIFF, COG, VRT: any raster GDAL
opens), so no block needs the whole band in memory.

The grid follows :func:`offroad.load_dem` rule for rule (band 1, nodata and masked cells
become NaN, north-up transforms only, a geographic CRS gets metre cells at the centre
latitude of the *whole* raster, a plain TIFF is 1 m cells unless told), so a tile's cells
are the whole-map DEM's cells.
"""

from __future__ import annotations

import os
import warnings
from dataclasses import dataclass, replace
from pathlib import Path

import dask.array as da
import numpy as np
from dask.base import tokenize

from offroad.dem import Dem
from offroad.errors import InvalidInputError
from offroad.fit import CellSizeWarning
from offroad.geo import open_raster
from offroad.io import metres_per_degree, warn_geographic_scale

__all__ = ["Grid", "WindowReader", "open_grid", "read_array"]


@dataclass(frozen=True)
class Grid:
    """What the tiled build needs of a raster: its path, size and georeferencing."""

    path: str
    rows: int
    cols: int
    #: rasterio's affine ``(a, b, c, d, e, f)``.
    transform: tuple[float, float, float, float, float, float]
    #: The CRS as WKT, or None.
    crs_wkt: str | None
    #: Band 1's nodata value, or None.
    nodata: float | None
    #: ``(dx, dy)`` in metres: the size slopes and distances use.
    cell_size_m: tuple[float, float]
    #: No georeferencing at all (a plain TIFF): the cell size is not the file's.
    bare: bool = False

    @property
    def shape(self) -> tuple[int, int]:
        """``(rows, cols)``."""
        return (self.rows, self.cols)


def _open(p: Path, what: str) -> Grid:
    with open_raster(p, what) as src:
        dtype = np.dtype(src.dtypes[0])
        a, b, c, d, e, f = (float(v) for v in tuple(src.transform)[:6])
        identity = bool(src.transform.is_identity)
        crs = src.crs
        nodata = None if src.nodata is None else float(src.nodata)
        rows, cols = int(src.height), int(src.width)
    if not np.issubdtype(dtype, np.number) or np.issubdtype(dtype, np.complexfloating):
        raise InvalidInputError(f"{p}: band 1 has non-real type {dtype}")
    transform = (a, b, c, d, e, f)
    if identity and crs is None:
        # No georeferencing at all (a plain TIFF): 1 m cells, local frame (D1).
        return Grid(str(p), rows, cols, transform, None, nodata, (1.0, 1.0), bare=True)
    if b != 0.0 or d != 0.0:
        raise InvalidInputError(
            f"{p}: rotated or sheared transform (b={b:g}, d={d:g}); "
            "only north-up rasters are supported: warp it first (gdalwarp)"
        )
    if a <= 0.0 or e >= 0.0:
        raise InvalidInputError(
            f"{p}: the transform is not north-up (pixel width {a:g}, height {e:g}); "
            "row 0 must be north and column 0 west (D1)"
        )
    cell_m = (a, -e)
    if crs is not None:
        if crs.is_geographic:
            lon_m, lat_m = metres_per_degree(f + e * rows / 2.0)
            cell_m = (a * lon_m, -e * lat_m)
            warn_geographic_scale(p, a, (f + e / 2.0, f + e * rows / 2.0, f + e * (rows - 0.5)))
        else:
            unit, factor = crs.linear_units_factor
            cell_m = (a * factor, -e * factor) if unit else cell_m
    wkt = None if crs is None else str(crs.to_wkt())
    return Grid(str(p), rows, cols, transform, wkt, nodata, cell_m)


def open_grid(
    path: str | os.PathLike[str], cell_size_m: float | tuple[float, float] | None = None
) -> Grid:
    """The grid of the DEM at ``path`` (its metadata; no cell is read).

    ``cell_size_m`` is the cell size of a raster without georeferencing (else 1 m, with
    a :class:`~offroad.CellSizeWarning`); a raster that carries one refuses it.

    Raises:
        InvalidInputError: the file is missing or unreadable, has no real band, a
            rotated or not north-up transform, fewer than 2 rows or columns, or a
            ``cell_size_m`` of its own; the message names the path.
    """
    p = Path(path)
    if not p.is_file():
        raise InvalidInputError(f"{p}: no such file")
    grid = _open(p, "raster")
    if grid.rows < 2 or grid.cols < 2:
        raise InvalidInputError(
            f"{p}: elevation needs at least 2 rows and 2 columns, got shape {grid.shape}"
        )
    if grid.bare:
        if cell_size_m is None:
            warnings.warn(CellSizeWarning(str(p), "a raster without georeferencing"), stacklevel=3)
            return grid
        try:
            size = Dem(np.zeros((2, 2)), cell_size_m=cell_size_m).cell_size_m
        except InvalidInputError as exc:
            raise InvalidInputError(f"{p}: {exc}") from None
        return replace(grid, cell_size_m=size)
    if cell_size_m is not None and Dem(np.zeros((2, 2)), cell_size_m).cell_size_m != (
        grid.cell_size_m
    ):
        dx, dy = grid.cell_size_m
        raise InvalidInputError(
            f"{p}: a cell size was given, but the file carries its own "
            f"({dx:g} x {dy:g} m): leave it out"
        )
    return grid


def open_companion(path: str | os.PathLike[str], dem: Grid, what: str) -> Grid:
    """The grid of a raster on the DEM's grid (surface codes, an obstacle mask), checked
    as :func:`offroad.io.load_raster_like` checks it: same shape, and the same CRS and
    transform when both carry a CRS."""
    p = Path(path)
    if not p.is_file():
        raise InvalidInputError(f"{p}: no such file")
    other = _open(p, f"{what} raster")
    if other.shape != dem.shape:
        raise InvalidInputError(
            f"{p}: the {what} raster has shape {other.shape}, the DEM {dem.shape}"
        )
    if dem.crs_wkt is not None and other.crs_wkt is not None:
        from rasterio.crs import CRS

        if CRS.from_wkt(other.crs_wkt) != CRS.from_wkt(dem.crs_wkt):
            raise InvalidInputError(f"{p}: the {what} raster's CRS differs from the DEM's")
        scale = max(abs(v) for v in dem.transform) or 1.0
        if not np.allclose(other.transform, dem.transform, rtol=1e-9, atol=1e-9 * scale):
            raise InvalidInputError(
                f"{p}: the {what} raster's grid {other.transform} differs from the DEM's "
                f"{dem.transform}"
            )
    return other


class WindowReader:
    """Band 1 of a raster as an array-like whose ``[rows, cols]`` reads that window
    (float64, NaN at nodata and masked cells). It holds only the path, so it pickles to
    the workers of a distributed cluster; every read opens the file (thread-safe)."""

    ndim = 2
    dtype = np.dtype(np.float64)

    def __init__(self, grid: Grid) -> None:
        self.path = grid.path
        self.shape = grid.shape

    def __getitem__(self, key: tuple[slice, slice]) -> np.ndarray:
        import rasterio
        from rasterio.errors import NotGeoreferencedWarning
        from rasterio.windows import Window

        rows, cols = (k.indices(n) for k, n in zip(key, self.shape, strict=True))
        if rows[2] != 1 or cols[2] != 1:
            raise InvalidInputError("a raster window must be a contiguous block")
        height, width = max(rows[1] - rows[0], 0), max(cols[1] - cols[0], 0)
        if height == 0 or width == 0:
            return np.empty((height, width), dtype=np.float64)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", NotGeoreferencedWarning)
            with rasterio.open(self.path) as src:
                band = src.read(1, window=Window(cols[0], rows[0], width, height), masked=True)
        return np.asarray(band.astype(np.float64).filled(np.nan))


def read_array(grid: Grid, chunks: tuple[int, int]) -> da.Array:
    """Band 1 of ``grid`` as a lazy dask array of ``chunks``, read window by window."""
    stat = Path(grid.path).stat()
    name = "offroad-raster-" + tokenize(grid.path, stat.st_mtime_ns, stat.st_size, chunks)
    return da.from_array(
        WindowReader(grid), chunks=chunks, name=name, lock=False, meta=np.empty((0, 0))
    )

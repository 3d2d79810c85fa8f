"""The layers GeoTIFF, written block by block (docs/tiled.md, "The output file").

One band per layer of :data:`offroad.LAYER_NAMES`, in that order, each band's
description its layer name; float64 bands (a GeoTIFF has one type for all its bands,
and the layers need float64 to equal the core's), the two masks ``impassable`` and
``undulating`` as 0/1 and ``surface`` as its class code; tiled, deflate-compressed with
the floating-point predictor, band-interleaved (a planner reads one layer without
decompressing the others), BigTIFF when it may pass 4 GiB; the DEM's CRS and transform.

The nodata value is the DEM's when it is negative (or NaN): no derived layer can take
a negative value (slopes, costs, σ, the potential are ≥ 0, masks 0/1, codes 0-7), so it
marks exactly the cells a layer has no value for (NaN in the core's arrays: nodata
elevation, and ``f_r`` on water and obstacles). A DEM without nodata, or with a nodata
value ≥ 0 (which a 0 % slope or an ``impassable`` of 0 would collide with), gets NaN.
"""

from __future__ import annotations

import math
import threading
import warnings
from pathlib import Path
from types import TracebackType
from typing import Any

import numpy as np

from offroad.errors import InvalidInputError
from offroad.terrain import LAYER_NAMES
from offroad.tiled.coarse import CoarseSums
from offroad.tiled.source import Grid

__all__ = ["BLOCK_SIDES", "LayerWriter", "block_side", "output_nodata"]

#: GeoTIFF tile sides tried, largest first (multiples of 16, as TIFF requires).
BLOCK_SIDES = (512, 256, 128, 64, 32, 16)


def output_nodata(dem_nodata: float | None) -> float:
    """The layers file's nodata value for a DEM whose nodata is ``dem_nodata``.

    >>> output_nodata(-9999.0), output_nodata(None), output_nodata(0.0)
    (-9999.0, nan, nan)
    """
    if dem_nodata is None or math.isnan(dem_nodata) or dem_nodata >= 0:
        return math.nan
    return float(dem_nodata)


def block_side(chunks: tuple[tuple[int, ...], tuple[int, ...]]) -> int:
    """The largest of :data:`BLOCK_SIDES` that divides every tile boundary, so that each
    dask block writes whole GeoTIFF tiles (else 256: GDAL then merges partial tiles).

    >>> block_side(((2048, 2048, 100), (2048, 7))), block_side(((23, 23, 5), (23, 9)))
    (512, 256)
    """
    inner = [c for axis in chunks for c in axis[:-1]]
    for side in BLOCK_SIDES:
        if all(c % side == 0 for c in inner):
            return side
    return 256


class LayerWriter:
    """An array-like target of :func:`dask.array.store`: ``writer[rows, cols] = block``
    writes a block of layers (a structured array, one field per layer) into every band.

    Writes are serialised by :attr:`lock`; after :meth:`close` a late write (a thread of
    an interrupted run finishing its tile) is dropped, never written to a closed file.
    With `coarse`, each block is also added to those coarse sums (the corridor planner's
    coarse grid, gathered as the tiles pass).
    """

    def __init__(
        self,
        path: Path,
        grid: Grid,
        *,
        block: int,
        tags: dict[str, str],
        coarse: CoarseSums | None = None,
    ) -> None:
        import rasterio
        from rasterio.crs import CRS
        from rasterio.errors import NotGeoreferencedWarning, RasterioError
        from rasterio.transform import Affine

        self.lock = threading.Lock()
        self.nodata = output_nodata(grid.nodata)
        #: Finite elevation cells written (0 at the end: the DEM is all nodata).
        self.finite_elevation = 0
        self.blocks_written = 0
        self.coarse = coarse
        self._closed = False
        profile: dict[str, Any] = {
            "driver": "GTiff",
            "height": grid.rows,
            "width": grid.cols,
            "count": len(LAYER_NAMES),
            "dtype": "float64",
            "crs": None if grid.crs_wkt is None else CRS.from_wkt(grid.crs_wkt),
            "transform": Affine(*grid.transform),
            "nodata": self.nodata,
            "tiled": True,
            "blockxsize": block,
            "blockysize": block,
            "compress": "deflate",
            "predictor": 3,
            "interleave": "band",
            "bigtiff": "IF_SAFER",
        }
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", NotGeoreferencedWarning)
                self._dst = rasterio.open(path, "w", **profile)
            for i, name in enumerate(LAYER_NAMES, 1):
                self._dst.set_band_description(i, name)
            self._dst.update_tags(**tags)
        except RasterioError as exc:
            raise InvalidInputError(f"{path}: cannot write GeoTIFF ({exc})") from None

    def _band(self, block: np.ndarray, name: str) -> np.ndarray:
        band = block[name]
        if band.dtype != np.float64:
            return band.astype(np.float64)
        if math.isnan(self.nodata):
            return np.ascontiguousarray(band)
        return np.where(np.isnan(band), self.nodata, band)

    def __setitem__(self, key: tuple[slice, slice], block: np.ndarray) -> None:
        from rasterio.windows import Window

        rows, cols = key
        window = Window.from_slices(rows, cols)
        with self.lock:
            if self._closed:
                return
            for i, name in enumerate(LAYER_NAMES, 1):
                self._dst.write(self._band(block, name), i, window=window)
            self.finite_elevation += int(np.count_nonzero(np.isfinite(block["elevation"])))
            if self.coarse is not None:
                self.coarse.add(
                    rows.start or 0,
                    cols.start or 0,
                    block["theta"],
                    block["impassable"],
                    block["surface_cost"],
                    block["potential"],
                )
            self.blocks_written += 1

    def close(self) -> None:
        """Flushes and closes the file (once; later writes are dropped)."""
        with self.lock:
            if not self._closed:
                self._closed = True
                self._dst.close()

    def __enter__(self) -> LayerWriter:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()

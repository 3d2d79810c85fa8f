"""The layers GeoTIFF of :func:`offroad.tiled.build_layers`, read by windows for the
tiled planners: its grid and tags, and any window of it as a terrain the core can
search (:class:`WindowTerrain`, the attributes the binding reads of an
``offroad.Terrain``).
"""

from __future__ import annotations

import json
import os
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from offroad.errors import InvalidInputError

__all__ = ["SEARCH_LAYERS", "LayerFile", "LayerParams", "WindowTerrain"]

#: The layers a search reads (the core's TerrainView).
SEARCH_LAYERS = ("elevation", "theta", "impassable", "surface_cost", "slope_penalty", "potential")


@dataclass
class WindowTerrain:
    """A window of the layers with the attributes the core reads of a Terrain."""

    elevation: np.ndarray
    theta: np.ndarray
    impassable: np.ndarray
    surface_cost: np.ndarray
    slope_penalty: np.ndarray
    potential: np.ndarray
    cell_size_m: tuple[float, float]
    params: LayerParams

    @property
    def shape(self) -> tuple[int, int]:
        """(rows, cols) of the window."""
        return (int(self.elevation.shape[0]), int(self.elevation.shape[1]))

    def nbytes(self) -> int:
        """Bytes held by the window's arrays."""
        return sum(int(getattr(self, n).nbytes) for n in SEARCH_LAYERS)


@dataclass(frozen=True)
class LayerParams:
    """What a search reads of the layers' cost parameters (the slope method of the
    heading limits' gradient), and all of them as the file's JSON tag holds them."""

    slope_method: str
    values: dict[str, Any]


def _cost_params(text: str | None, path: Path) -> LayerParams:
    if text is None:
        raise InvalidInputError(
            f"{path}: no offroad_cost_params tag: not a layers file of offroad.tiled.build_layers"
        )
    try:
        values = json.loads(text)
        return LayerParams(slope_method=str(values["slope_method"]), values=values)
    except (ValueError, TypeError, KeyError) as exc:
        raise InvalidInputError(f"{path}: bad offroad_cost_params tag ({exc})") from None


class LayerFile:
    """An open layers GeoTIFF: ``shape``, ``transform``, ``crs_wkt``, ``cell_size_m``,
    ``params``, and :meth:`read` of any window, with GDAL's block cache bounded to
    `cache_mb` while it is open. Close it (or use ``with``)."""

    def __init__(self, path: str | os.PathLike[str], cache_mb: int = 64) -> None:
        import rasterio
        from rasterio.errors import NotGeoreferencedWarning, RasterioError

        self.path = Path(path)
        if not self.path.is_file():
            raise InvalidInputError(f"{self.path}: no such layers file")
        # GDAL's block cache holds decoded blocks, which the windows of neighbouring
        # tiles share (their rings): bounded here (5 % of RAM by default) so the
        # planner's memory budget holds it.
        # rasterio hands an integer GDAL_CACHEMAX to GDAL as bytes.
        self._env = rasterio.Env(GDAL_CACHEMAX=max(int(cache_mb), 8) * 2**20)
        self._env.__enter__()
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", NotGeoreferencedWarning)
                self._ds = rasterio.open(self.path)
        except RasterioError as exc:
            self._env.__exit__(None, None, None)
            raise InvalidInputError(f"{self.path}: cannot read GeoTIFF ({exc})") from None
        try:
            self._read_metadata()
        except InvalidInputError:
            self.close()
            raise

    def _read_metadata(self) -> None:
        ds = self._ds
        names = list(ds.descriptions)
        missing = [n for n in SEARCH_LAYERS if n not in names]
        if missing:
            raise InvalidInputError(
                f"{self.path}: not a layers file of offroad.tiled.build_layers "
                f"(no band named {', '.join(missing)}; bands: {names})"
            )
        self._band = {n: names.index(n) + 1 for n in SEARCH_LAYERS}
        tags = ds.tags()
        try:
            dx, dy = (float(v) for v in tags["offroad_cell_size_m"].split(","))
        except (KeyError, ValueError):
            raise InvalidInputError(f"{self.path}: no offroad_cell_size_m tag") from None
        self.cell_size_m = (dx, dy)
        self.params = _cost_params(tags.get("offroad_cost_params"), self.path)
        #: The build's unique id (None for files of builds before it was written): what
        #: ties the coarse sums beside the file to it.
        self.build_id: str | None = tags.get("offroad_build_id") or None
        self.shape = (int(ds.height), int(ds.width))
        t = ds.transform
        self.transform = (t.a, t.b, t.c, t.d, t.e, t.f)
        self.crs_wkt = ds.crs.to_wkt() if ds.crs is not None else None
        #: The CRS as `offroad.Dem` holds it ("EPSG:32633" when it has a code, else WKT).
        self.crs = ds.crs.to_string() if ds.crs is not None else None
        self._nodata = ds.nodata

    @property
    def identity(self) -> str:
        """What ties a sidecar to this file: its build id, or for a file of an older
        build its size and modification time."""
        if self.build_id is not None:
            return self.build_id
        st = self.path.stat()
        return f"file:{st.st_size}:{st.st_mtime_ns}"

    def close(self) -> None:
        """Closes the file."""
        self._ds.close()
        self._env.__exit__(None, None, None)

    def __enter__(self) -> LayerFile:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def read(
        self, rows: tuple[int, int], cols: tuple[int, int], names: tuple[str, ...]
    ) -> dict[str, np.ndarray]:
        """The float64 values of the layers `names` in rows ``[r0, r1)`` and cols
        ``[c0, c1)`` (inside the map), nodata as NaN."""
        from rasterio.windows import Window

        (r0, r1), (c0, c1) = rows, cols
        window = Window(c0, r0, c1 - c0, r1 - r0)
        out = {}
        for n in names:
            a = self._ds.read(self._band[n], window=window, out_dtype=np.float64)
            if self._nodata is not None and not np.isnan(self._nodata):
                a[a == self._nodata] = np.nan
            out[n] = a
        return out

    def window(
        self, rows: tuple[int, int], cols: tuple[int, int], blocked: np.ndarray
    ) -> WindowTerrain:
        """The window as a terrain; `blocked` (the window's shape) adds impassable cells."""
        a = self.read(rows, cols, SEARCH_LAYERS)
        impassable = (a["impassable"] != 0) | np.isnan(a["impassable"]) | blocked
        return WindowTerrain(
            elevation=np.ascontiguousarray(a["elevation"]),
            theta=np.ascontiguousarray(a["theta"]),
            impassable=np.ascontiguousarray(impassable),
            surface_cost=np.ascontiguousarray(a["surface_cost"]),
            slope_penalty=np.ascontiguousarray(a["slope_penalty"]),
            potential=np.ascontiguousarray(a["potential"]),
            cell_size_m=self.cell_size_m,
            params=self.params,
        )

    def cell_to_xy(self, cells: np.ndarray) -> np.ndarray:
        """Cell centres in the file's CRS (n×2 x, y)."""
        a, b, c, d, e, f = self.transform
        rc = np.asarray(cells, dtype=np.float64) + 0.5
        x = c + rc[:, 1] * a + rc[:, 0] * b
        y = f + rc[:, 1] * d + rc[:, 0] * e
        return np.column_stack([x, y])

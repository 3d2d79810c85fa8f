"""DEM input and layer output: ``.npy``, ``.npz``, ESRI ASCII grid and GeoTIFF (D1).

The only module that imports rasterio (and fiona and shapely), and only inside the functions that need
it, so that ``import offroad`` stays light and works without GDAL. Every failure
to read raises :class:`~offroad.errors.InvalidInputError` naming the path; every
write is atomic (a temporary file in the target directory, then ``os.replace``),
so a failed write never leaves a half-written file behind.

Formats read by :func:`load_dem`, chosen by the file suffix:

- ``.npy``: a 2-D array, origin ``(0, 0)``, no CRS; the cell size is
  ``cell_size_m`` (1 m when not given, with a :class:`~offroad.CellSizeWarning`).
- ``.npz``: the array ``elevation`` (or else the first array that is not
  metadata); optional arrays
  ``cell_size_m`` (one number or ``(dx, dy)``, metres), ``origin`` ``(x0, y0)``
  of the top-left corner and ``crs`` (a string). Without a stored
  ``cell_size_m`` the cell size is ``cell_size_m`` (1 m when not given, with a
  :class:`~offroad.CellSizeWarning`); a given one must agree with the stored one.
- ``.asc``: ESRI ASCII grid, parsed here by :func:`read_asc`: ``ncols``,
  ``nrows``, ``xllcorner|xllcenter``, ``yllcorner|yllcenter``, ``cellsize``
  or ``dx``+``dy``, optional ``NODATA_value``; nodata becomes NaN.
- anything else (``.tif``, ``.tiff``, ``.vrt``, …): a raster opened by rasterio;
  band 1 is the elevation and further bands are ignored (a DEM has one
  meaningful band; GDAL tools make the same choice by default). Nodata becomes NaN, the
  CRS and transform are kept, rotated or sheared transforms are rejected, and a
  geographic CRS (degrees) gets its cell size converted to metres at the DEM's
  centre latitude on the WGS84 ellipsoid (``Dem.crs_cell_size`` keeps degrees).
  A plain TIFF without georeferencing is read like a ``.npy`` (``cell_size_m``,
  else 1 m with a warning).

Vector obstacles (:func:`rasterize_obstacles`, ``pip install offroad[vector]``) live in
:mod:`offroad.vector_io` and are re-exported here.
"""

from __future__ import annotations

import math
import os
import warnings
import zipfile
from collections.abc import Callable, Mapping
from pathlib import Path

import numpy as np
import numpy.typing as npt

from offroad import _core
from offroad._atomic import atomic_path
from offroad.dem import Dem
from offroad.errors import InvalidInputError
from offroad.fit import CellSizeWarning, GeographicScaleWarning
from offroad.geo import (
    is_geographic,
    lonlat_bounds,
    lonlat_to_xy,
    metres_per_degree,
    open_raster,
    reproject_dem,
    reproject_to_dem,
    utm_crs,
    warn_geographic_scale,
)
from offroad.terrain import LAYER_NAMES, Terrain
from offroad.vector_io import (
    DEFAULT_POINT_RADIUS_M,
    MISSING_EXTRA,
    MissingExtraError,
    rasterize_obstacles,
)

__all__ = [
    "DEFAULT_POINT_RADIUS_M",
    "MISSING_EXTRA",
    "MissingExtraError",
    "is_geographic",
    "load_dem",
    "load_raster_like",
    "lonlat_bounds",
    "lonlat_to_xy",
    "metres_per_degree",
    "rasterize_obstacles",
    "read_asc",
    "reproject_dem",
    "reproject_to_dem",
    "utm_crs",
    "write_asc",
    "write_geotiff",
    "write_layers",
]


def load_dem(
    path: str | os.PathLike[str],
    cell_size_m: float | tuple[float, float] | None = None,
    *,
    reproject: str | None = None,
) -> Dem:
    """Reads a DEM from ``.npy``, ``.npz``, ``.asc`` or any raster rasterio opens.

    ``cell_size_m`` (metres, one number or ``(dx, dy)``) is the cell size of a file
    that carries none (``.npy``, a ``.npz`` without ``cell_size_m``, a TIFF without
    georeferencing); without it such a file is read as 1 m cells and a
    :class:`~offroad.CellSizeWarning` says so.

    ``reproject`` (``"utm"`` or a projected CRS such as ``"EPSG:32633"``) warps a
    georeferenced DEM onto that CRS with square metre cells
    (:func:`offroad.io.reproject_dem`): the way to metre-true cells on every row of a
    geographic DEM, which otherwise takes the east-west size of its centre latitude
    (with a :class:`~offroad.GeographicScaleWarning` when that is more than 0.5 %
    off at its top or bottom row). Cells, ``x, y`` and outputs are then those of the
    new grid and CRS.

    Raises:
        InvalidInputError: the file is missing, unreadable, corrupt, not a
            raster, has a rotated/sheared transform, or holds an invalid DEM;
            ``cell_size_m`` is given for a file with a cell size of its own;
            ``reproject`` for a DEM without a CRS or a target that is not a
            projected CRS; the message names the path.
    """
    if reproject is not None:
        with warnings.catch_warnings():
            # Reprojecting is what the warning asks for.
            warnings.simplefilter("ignore", GeographicScaleWarning)
            dem = load_dem(path, cell_size_m)
        try:
            return reproject_dem(dem, reproject)
        except InvalidInputError as exc:
            raise InvalidInputError(f"{Path(path)}: {exc}") from None
    p = Path(path)
    if not p.is_file():
        raise InvalidInputError(f"{p}: no such file")
    suffix = p.suffix.lower()
    reader: Callable[[Path], tuple[Dem, str | None]]
    reader = {".npy": _load_npy, ".npz": _load_npz, ".asc": _load_asc}.get(suffix, _load_raster)
    try:
        dem, bare = reader(p)
    except InvalidInputError as exc:
        msg = str(exc)
        raise InvalidInputError(msg if msg.startswith(str(p)) else f"{p}: {msg}") from None
    if bare is None:
        if (
            cell_size_m is not None
            and Dem(dem.elevation, cell_size_m).cell_size_m != dem.cell_size_m
        ):
            dx, dy = dem.cell_size_m
            raise InvalidInputError(
                f"{p}: a cell size was given, but the file carries its own "
                f"({dx:g} x {dy:g} m): leave it out"
            )
        return dem
    if cell_size_m is None:
        warnings.warn(CellSizeWarning(str(p), bare), stacklevel=2)
        return dem
    try:
        return Dem(dem.elevation, cell_size_m=cell_size_m, origin=dem.origin, crs=dem.crs)
    except InvalidInputError as exc:
        raise InvalidInputError(f"{p}: {exc}") from None


# Each reader returns the DEM and, for a file without a cell size, what it is
# (for the CellSizeWarning), else None.


def _load_asc(p: Path) -> tuple[Dem, str | None]:
    return read_asc(p), None


def _load_npy(p: Path) -> tuple[Dem, str | None]:
    try:
        with open(p, "rb") as fh:  # our own handle: np.load leaks it on corrupt files
            arr = np.load(fh, allow_pickle=False)
    except (OSError, ValueError, EOFError) as exc:
        raise InvalidInputError(f"{p}: not a readable .npy array ({exc})") from None
    return Dem(arr), "a .npy array"


_NPZ_META = ("cell_size_m", "origin", "crs")


def _load_npz(p: Path) -> tuple[Dem, str | None]:
    try:
        with open(p, "rb") as fh, np.load(fh, allow_pickle=False) as z:
            data = {k: z[k] for k in z.files}
    except (OSError, ValueError, EOFError, zipfile.BadZipFile) as exc:
        raise InvalidInputError(f"{p}: not a readable .npz archive ({exc})") from None
    grids = [k for k in data if k not in _NPZ_META]
    if "elevation" not in data and not grids:
        raise InvalidInputError(f"{p}: the .npz archive holds no elevation array")
    elevation = data["elevation"] if "elevation" in data else data[grids[0]]
    cell = data.get("cell_size_m", 1.0)
    origin = data.get("origin", (0.0, 0.0))
    crs = data.get("crs")
    dem = Dem(
        elevation,
        cell_size_m=np.asarray(cell).tolist(),
        origin=np.asarray(origin).tolist(),
        crs=None if crs is None else str(crs.item() if crs.shape == () else crs),
    )
    return dem, None if "cell_size_m" in data else "a .npz archive without cell_size_m"


def load_raster_like(path: str | os.PathLike[str], dem: Dem, what: str = "raster") -> np.ndarray:
    """Reads a companion raster (surface codes, an obstacle mask) on ``dem``'s grid.

    Any format :func:`load_dem` reads; returns band 1 as a writable float64 array
    with NaN at nodata cells. The raster must have ``dem.shape``; when both carry
    a CRS they must agree, and when both are georeferenced their transforms too.

    Raises:
        InvalidInputError: unreadable file, another shape, CRS or grid; the message
            names ``what`` and the path.
    """
    with warnings.catch_warnings():
        # A companion raster takes the DEM's grid: its own cell size does not matter.
        warnings.simplefilter("ignore", CellSizeWarning)
        other = load_dem(path)
    p = Path(path)
    if other.shape != dem.shape:
        raise InvalidInputError(
            f"{p}: the {what} raster has shape {other.shape}, the DEM {dem.shape}"
        )
    if dem.crs is not None and other.crs is not None:
        if other.crs != dem.crs:
            raise InvalidInputError(
                f"{p}: the {what} raster's CRS {other.crs} differs from the DEM's {dem.crs}"
            )
        scale = max(abs(v) for v in dem.transform) or 1.0
        if not np.allclose(other.transform, dem.transform, rtol=1e-9, atol=1e-9 * scale):
            raise InvalidInputError(
                f"{p}: the {what} raster's grid {other.transform} differs from the DEM's "
                f"{dem.transform}"
            )
    return np.array(other.elevation)


# ---------------------------------------------------------------- ESRI ASCII grid


def read_asc(path: str | os.PathLike[str]) -> Dem:
    """Parses an ESRI ASCII grid strictly; nodata cells become NaN.

    Header lines are ``key value`` (keys case-insensitive, any order, each at most
    once); then exactly ``nrows × ncols`` numbers, row 0 north. The parser is the
    Rust core's (``offroad_core::asc``, exposed as ``_core.parse_asc``): it counts
    the values before allocating, so a header declaring an absurd size is refused
    without using the memory it claims.

    Raises:
        InvalidInputError: a non-ASCII byte, a missing, duplicate or unknown header
            key, a bad or non-finite number, an absurd size, or too few/many
            values (truncated or corrupt file); the message names the path.
    """
    p = Path(path)
    try:
        data = p.read_bytes()
    except OSError as exc:
        raise InvalidInputError(f"{p}: cannot read as an ASCII grid ({exc})") from None
    try:
        g = _core.parse_asc(data)
    except InvalidInputError as exc:
        raise InvalidInputError(f"{p}: {exc}") from None
    return Dem(g["values"], cell_size_m=g["cell_size"], origin=g["origin"])


def write_asc(path: str | os.PathLike[str], dem: Dem, nodata: float = -9999.0) -> Path:
    """Writes ``dem`` as an ESRI ASCII grid (NaN → ``nodata``), atomically; returns the path.

    Values are written with 17 significant digits, so reading back is exact. The
    CRS is not stored (the format has none).
    """
    p = Path(path)
    if np.any(dem.elevation == nodata):
        raise InvalidInputError(f"{p}: the elevation contains the nodata value {nodata:g}")
    dx, dy = dem.crs_cell_size
    left, bottom, _, _ = dem.bounds
    rows, cols = dem.shape
    size = f"cellsize {dx!r}\n" if dx == dy else f"dx {dx!r}\ndy {dy!r}\n"
    head = (
        f"ncols {cols}\nnrows {rows}\nxllcorner {left!r}\nyllcorner {bottom!r}\n"
        f"{size}NODATA_value {nodata!r}\n"
    )
    values = np.where(np.isnan(dem.elevation), nodata, dem.elevation)
    with atomic_path(p) as tmp:
        with open(tmp, "w", encoding="ascii") as f:
            f.write(head)
            np.savetxt(f, values, fmt="%.17g")
    return p


# ---------------------------------------------------------------- GeoTIFF (rasterio)


def _load_raster(p: Path) -> tuple[Dem, str | None]:
    with open_raster(p) as src:
        band = src.read(1, masked=True)
        transform = src.transform
        crs = src.crs
    if not np.issubdtype(band.dtype, np.number) or np.issubdtype(band.dtype, np.complexfloating):
        raise InvalidInputError(f"{p}: band 1 has non-real type {band.dtype}")
    elevation = band.astype(np.float64).filled(np.nan)
    if transform.is_identity and crs is None:
        # No georeferencing at all (a plain TIFF): 1 m cells, local frame (D1).
        return Dem(elevation), "a raster without georeferencing"
    a, b, c, d, e, f = (float(v) for v in tuple(transform)[:6])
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
    crs_cell = (a, -e)
    cell_m = crs_cell
    crs_str = None
    if crs is not None:
        crs_str = crs.to_string() or crs.to_wkt()
        if crs.is_geographic:
            rows = elevation.shape[0]
            lat = f + e * rows / 2.0
            lon_m, lat_m = metres_per_degree(lat)
            cell_m = (a * lon_m, -e * lat_m)
            warn_geographic_scale(p, a, (f + e / 2.0, lat, f + e * (rows - 0.5)))
        else:
            unit, factor = crs.linear_units_factor
            cell_m = (a * factor, -e * factor) if unit else crs_cell
    dem = Dem(elevation, cell_size_m=cell_m, origin=(c, f), crs=crs_str, crs_cell_size=crs_cell)
    return dem, None


def write_geotiff(
    path: str | os.PathLike[str],
    array: npt.ArrayLike,
    dem: Dem,
    nodata: float | None = None,
    *,
    description: str | None = None,
    tags: Mapping[str, str] | None = None,
) -> Path:
    """Writes one layer as a single-band GeoTIFF with ``dem``'s CRS and transform,
    the band's ``description`` and metadata ``tags`` when given.

    Bool arrays are written as uint8 (0/1) and float16 as float32; other numeric
    types keep their dtype. The write is atomic. Returns the path.

    Raises:
        InvalidInputError: the array's shape differs from ``dem.shape`` or its
            type cannot be written.
    """
    import rasterio
    from rasterio.errors import CRSError, NotGeoreferencedWarning, RasterioError
    from rasterio.transform import Affine

    p = Path(path)
    arr = np.asarray(array)
    if arr.shape != dem.shape:
        raise InvalidInputError(f"{p}: the layer has shape {arr.shape}, the DEM {dem.shape}")
    if arr.dtype == np.bool_:
        arr = arr.astype(np.uint8)
    elif arr.dtype == np.float16:
        arr = arr.astype(np.float32)
    if not (np.issubdtype(arr.dtype, np.integer) or np.issubdtype(arr.dtype, np.floating)):
        raise InvalidInputError(f"{p}: cannot write a layer of type {arr.dtype}")
    profile = {
        "driver": "GTiff",
        "height": arr.shape[0],
        "width": arr.shape[1],
        "count": 1,
        "dtype": arr.dtype.name,
        "crs": dem.crs,
        "transform": Affine(*dem.transform),
        "nodata": nodata,
    }
    with atomic_path(p) as tmp:
        try:
            with warnings.catch_warnings():
                # A local DEM's transform (1, 0, 0, 0, -1, 0) is GDAL's default; fine.
                warnings.simplefilter("ignore", NotGeoreferencedWarning)
                with rasterio.open(tmp, "w", **profile) as dst:
                    dst.write(arr, 1)
                    if description is not None:
                        dst.set_band_description(1, description)
                    if tags:
                        dst.update_tags(1, **tags)
        except (RasterioError, CRSError) as exc:
            raise InvalidInputError(f"{p}: cannot write GeoTIFF ({exc})") from None
    return p


def write_layers(terrain: Terrain, out_dir: str | os.PathLike[str]) -> list[Path]:
    """Writes every layer of ``terrain`` as ``<out_dir>/<name>.tif``; returns the paths.

    Float layers that hold NaN (nodata elevation, ``f_r`` on water/obstacles) get
    NaN as their nodata value; ``out_dir`` is created if needed.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for name in LAYER_NAMES:
        layer = terrain.layer(name)
        has_nan = np.issubdtype(layer.dtype, np.floating) and bool(np.isnan(layer).any())
        nodata = math.nan if has_nan else None
        paths.append(write_geotiff(out / f"{name}.tif", layer, terrain.dem, nodata=nodata))
    return paths


def raster_grid(path: str | os.PathLike[str]) -> tuple[tuple[int, int], bool] | None:
    """``((rows, cols), is_layers_file)`` of a raster from its metadata alone (no cell is
    read), or None when rasterio cannot open it (an ``.npy``, an ``.asc``). A layers file
    is the GeoTIFF of `offroad.tiled.build_layers`: a band per layer named as in
    `offroad.LAYER_NAMES` and its ``offroad_cost_params`` tag."""
    import rasterio
    from rasterio.errors import NotGeoreferencedWarning, RasterioError

    p = Path(path)
    if p.suffix.lower() in {".npy", ".npz", ".asc"} or not p.is_file():
        return None
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", NotGeoreferencedWarning)
            with rasterio.open(p) as ds:
                names = set(ds.descriptions)
                layers = set(LAYER_NAMES) <= names and "offroad_cost_params" in ds.tags()
                return (int(ds.height), int(ds.width)), layers
    except RasterioError:
        return None

"""Coordinates and rasters across CRSs, on a DEM's grid: metres per degree on the
WGS84 ellipsoid (and the warning for a geographic DEM too tall for one east-west cell
size), WGS84 lon/lat to the DEM's CRS and its bounds in lon/lat, whether a CRS is
geographic, a class raster in any CRS and resolution reprojected onto the DEM grid,
and a DEM warped onto square metre cells of a projected CRS (rasterio/GDAL).
Re-exported by :mod:`offroad.io`.
"""

from __future__ import annotations

import contextlib
import math
import os
import warnings
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np

from offroad.dem import Dem
from offroad.errors import InvalidInputError
from offroad.fit import GEOGRAPHIC_SCALE_TOLERANCE, GeographicScaleWarning

__all__ = [
    "is_geographic",
    "lonlat_bounds",
    "lonlat_to_xy",
    "metres_per_degree",
    "open_raster",
    "reproject_dem",
    "reproject_to_dem",
    "utm_crs",
]


#: WGS84 semi-major axis (m) and first eccentricity squared.
_WGS84_A_M = 6_378_137.0
_WGS84_E2 = 6.694_379_990_14e-3


def metres_per_degree(lat_deg: float) -> tuple[float, float]:
    """Length in metres of one degree of longitude and of latitude at ``lat_deg``, WGS84.

    Uses the ellipsoid's radii of curvature: the parallel's radius ``N·cos φ`` and
    the meridian's ``M = a(1−e²)/(1−e² sin² φ)^{3/2}``.

    >>> [round(v, 1) for v in metres_per_degree(0.0)]
    [111319.5, 110574.3]
    >>> [round(v, 1) for v in metres_per_degree(45.0)]
    [78846.8, 111131.8]
    """
    phi = math.radians(lat_deg)
    w = 1.0 - _WGS84_E2 * math.sin(phi) ** 2
    n = _WGS84_A_M / math.sqrt(w)
    m = _WGS84_A_M * (1.0 - _WGS84_E2) / w**1.5
    rad = math.pi / 180.0
    return (n * math.cos(phi) * rad, m * rad)


def warn_geographic_scale(p: Path, a_deg: float, lats: tuple[float, float, float]) -> None:
    """A :class:`GeographicScaleWarning` when the east-west cell size at the top or
    bottom row's latitude (``lats``: top row, centre, bottom row) differs from the
    centre's by more than :data:`~offroad.fit.GEOGRAPHIC_SCALE_TOLERANCE`."""
    top, centre, bottom = (a_deg * metres_per_degree(max(-90.0, min(90.0, x)))[0] for x in lats)
    if centre > 0.0 and max(abs(top / centre - 1.0), abs(bottom / centre - 1.0)) > (
        GEOGRAPHIC_SCALE_TOLERANCE
    ):
        warnings.warn(GeographicScaleWarning(str(p), top, centre, bottom), stacklevel=4)


@contextlib.contextmanager
def open_raster(path: str | os.PathLike[str], noun: str = "raster") -> Iterator[Any]:
    """The raster at `path` open for reading (rasterio; no warning for a plain TIFF
    without georeferencing), with at least one band. A GDAL failure to open or read it
    inside the block is an :class:`InvalidInputError` naming the path and `noun`.

    Raises:
        InvalidInputError: not a readable raster, or one without bands.
    """
    import rasterio
    from rasterio.errors import NotGeoreferencedWarning, RasterioError

    p = Path(path)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", NotGeoreferencedWarning)
            src = rasterio.open(p)
        with src:
            if src.count < 1:
                raise InvalidInputError(f"{p}: the {noun} has no bands")
            yield src
    except RasterioError as exc:
        raise InvalidInputError(f"{p}: not a readable {noun} ({exc})") from None


def lonlat_to_xy(dem: Dem, lon: float, lat: float) -> tuple[float, float]:
    """WGS84 longitude/latitude (degrees) → (x, y) in the DEM's CRS.

    Raises:
        InvalidInputError: the DEM has no CRS, or the point cannot be transformed.
    """
    if dem.crs is None:
        raise InvalidInputError(
            "longitude/latitude points need a georeferenced DEM (this one has no CRS)"
        )
    if not (
        math.isfinite(lon)
        and math.isfinite(lat)
        and -180.0 <= lon <= 360.0
        and -90.0 <= lat <= 90.0
    ):
        raise InvalidInputError(f"({lon}, {lat}) is not a longitude/latitude pair in degrees")
    from rasterio.crs import CRS
    from rasterio.errors import CRSError
    from rasterio.warp import transform

    try:
        xs, ys = transform(CRS.from_epsg(4326), CRS.from_user_input(dem.crs), [lon], [lat])
    except (CRSError, ValueError) as exc:
        raise InvalidInputError(
            f"cannot transform ({lon}, {lat}) to the DEM's CRS: {exc}"
        ) from None
    x, y = float(xs[0]), float(ys[0])
    if not (math.isfinite(x) and math.isfinite(y)):
        raise InvalidInputError(f"({lon}, {lat}) has no position in the DEM's CRS")
    return x, y


def lonlat_bounds(dem: Dem) -> tuple[float, float, float, float]:
    """``(west, south, east, north)`` of a georeferenced DEM in WGS84 degrees (the
    DEM's bounds transformed with densified edges).

    Raises:
        InvalidInputError: the DEM has no CRS, or its bounds cannot be transformed.
    """
    if dem.crs is None:
        raise InvalidInputError("the DEM has no CRS, so it has no longitude/latitude bounds")
    from rasterio.crs import CRS
    from rasterio.errors import CRSError
    from rasterio.warp import transform_bounds

    try:
        w, s, e, n = transform_bounds(
            CRS.from_user_input(dem.crs), CRS.from_epsg(4326), *dem.bounds, densify_pts=21
        )
    except (CRSError, ValueError) as exc:
        raise InvalidInputError(f"cannot transform the DEM's bounds to lon/lat: {exc}") from None
    return float(w), float(s), float(e), float(n)


def is_geographic(dem: Dem) -> bool:
    """Whether the DEM's CRS is geographic (x, y are longitude and latitude in degrees)."""
    if dem.crs is None:
        return False
    from rasterio.crs import CRS
    from rasterio.errors import CRSError

    try:
        return bool(CRS.from_user_input(dem.crs).is_geographic)
    except CRSError:
        return False


def reproject_to_dem(
    path: str | os.PathLike[str], dem: Dem, what: str = "raster"
) -> tuple[np.ndarray, np.ndarray]:
    """Reads band 1 of a raster of class codes in any CRS and resolution onto
    ``dem``'s grid with nearest-neighbour resampling (rasterio/GDAL's ``reproject``
    with the exact transformer): each DEM cell takes the code of the land-cover
    cell that contains its centre.

    Returns ``(values, valid)``: int64 codes of ``dem.shape`` and a bool mask, False
    at the raster's nodata cells and at DEM cells outside its extent (``values`` is 0
    there). A DEM without a CRS takes only a raster without one on the same grid
    (:func:`load_raster_like`).

    Raises:
        InvalidInputError: unreadable file, non-integer codes, a CRS on one side only.
    """
    import rasterio
    from rasterio.crs import CRS
    from rasterio.enums import Resampling
    from rasterio.errors import RasterioError
    from rasterio.warp import reproject

    p = Path(path)
    with open_raster(p, f"{what} raster") as src:
        band = src.read(1, masked=True)
        src_transform, src_crs = src.transform, src.crs
    if not np.issubdtype(band.dtype, np.number) or np.issubdtype(band.dtype, np.complexfloating):
        raise InvalidInputError(f"{p}: band 1 of the {what} raster has type {band.dtype}")
    src_valid = ~np.ma.getmaskarray(band)
    data = np.asarray(band.filled(0))
    if np.issubdtype(data.dtype, np.floating):
        src_valid &= np.isfinite(data)
        data = np.where(src_valid, data, 0)
        if np.any(data != np.round(data)):
            raise InvalidInputError(f"{p}: the {what} raster must hold integer class codes")
    data = data.astype(np.int64)
    if dem.crs is None or src_crs is None:
        if (dem.crs is None) != (src_crs is None):
            side = "the DEM has no CRS" if dem.crs is None else f"{p} has no CRS"
            raise InvalidInputError(
                f"{p}: cannot reproject the {what} raster onto the DEM grid: {side}"
            )
        if data.shape != dem.shape:
            raise InvalidInputError(
                f"{p}: the {what} raster has shape {data.shape}, the DEM {dem.shape}; "
                "without a CRS it must be on the DEM grid"
            )
        return data, src_valid
    dst_transform = rasterio.Affine(*dem.transform)
    dst_crs = CRS.from_user_input(dem.crs)
    values = np.zeros(dem.shape, dtype=np.int64)
    valid = np.zeros(dem.shape, dtype=np.uint8)
    try:
        for source, destination in ((data, values), (src_valid.astype(np.uint8), valid)):
            reproject(
                source,
                destination,
                src_transform=src_transform,
                src_crs=src_crs,
                src_nodata=None,
                dst_transform=dst_transform,
                dst_crs=dst_crs,
                dst_nodata=None,
                resampling=Resampling.nearest,
                # The exact transformer: GDAL's default approximation (0.125 pixel)
                # may move a class boundary by a cell.
                tolerance=0.0,
            )
    except RasterioError as exc:
        raise InvalidInputError(f"{p}: cannot reproject the {what} raster ({exc})") from None
    ok = valid.astype(bool)
    values[~ok] = 0
    return values, ok


def utm_crs(lon: float, lat: float) -> str:
    """The WGS84 UTM zone of the point ``(lon, lat)`` (degrees), as ``EPSG:326zz``
    (north) or ``EPSG:327zz`` (south): metre-true to 0.1 % within about 3° of the
    zone's meridian at mid latitudes (scale factor 0.9996 on it).

    >>> utm_crs(10.5, 45.0), utm_crs(-70.6, -33.4), utm_crs(179.99, 0.0)
    ('EPSG:32632', 'EPSG:32719', 'EPSG:32660')

    Raises:
        InvalidInputError: not a longitude/latitude pair, or beyond UTM's 84° N / 80° S.
    """
    if not (math.isfinite(lon) and math.isfinite(lat) and -180.0 <= lon <= 180.0):
        raise InvalidInputError(f"({lon}, {lat}) is not a longitude/latitude pair in degrees")
    if not -80.0 <= lat <= 84.0:
        raise InvalidInputError(
            f"latitude {lat:g}° is beyond UTM (80° S to 84° N): give a polar projected CRS "
            "instead (e.g. EPSG:3413 or EPSG:3031)"
        )
    zone = min(int((lon + 180.0) // 6.0) + 1, 60)
    return f"EPSG:{32600 + zone if lat >= 0.0 else 32700 + zone}"


def reproject_dem(dem: Dem, target: str = "utm") -> Dem:
    """``dem`` warped onto a projected CRS with square metre cells, so that every cell
    is one size in metres (a geographic DEM's east-west size otherwise shrinks with
    ``cos φ`` from row to row, docs/terrain.md).

    ``target`` is ``"utm"`` (the UTM zone of the DEM's centre, :func:`utm_crs`) or any
    projected CRS rasterio understands (``"EPSG:32633"``, a WKT or PROJ string). The
    new grid covers the DEM's extent (GDAL's ``calculate_default_transform``) with
    cells of the finer of the DEM's two metric cell sizes; elevations are resampled
    bilinearly, nodata (NaN) stays nodata and cells outside the source are nodata.

    Raises:
        InvalidInputError: the DEM has no CRS, or ``target`` is not a projected CRS.
    """
    from rasterio.crs import CRS
    from rasterio.enums import Resampling
    from rasterio.errors import CRSError, RasterioError
    from rasterio.transform import Affine
    from rasterio.warp import calculate_default_transform, reproject

    if dem.crs is None:
        raise InvalidInputError("reprojecting needs a georeferenced DEM (this one has no CRS)")
    src_crs = CRS.from_user_input(dem.crs)
    if target == "utm":
        left, bottom, right, top = lonlat_bounds(dem)
        target = utm_crs((left + right) / 2.0, (bottom + top) / 2.0)
    try:
        dst_crs = CRS.from_user_input(target)
    except CRSError as exc:
        raise InvalidInputError(f"not a CRS: {target!r} ({exc})") from None
    if not dst_crs.is_projected:
        raise InvalidInputError(f"{target} is not a projected CRS: give one in metres, or utm")
    unit, factor = dst_crs.linear_units_factor
    res_m = min(dem.cell_size_m)
    res = res_m / factor if unit else res_m
    rows, cols = dem.shape
    left, bottom, right, top = dem.bounds
    try:
        with warnings.catch_warnings():
            # rasterio's own `Affine * Affine` (affine ≥ 2.4 asks for `@`).
            warnings.simplefilter("ignore", PendingDeprecationWarning)
            transform, width, height = calculate_default_transform(
                src_crs, dst_crs, cols, rows, left, bottom, right, top, resolution=res
            )
        out = np.full((int(height), int(width)), np.nan)
        reproject(
            np.ascontiguousarray(dem.elevation, dtype=np.float64),
            out,
            src_transform=Affine(*dem.transform),
            src_crs=src_crs,
            src_nodata=np.nan,
            dst_transform=transform,
            dst_crs=dst_crs,
            dst_nodata=np.nan,
            resampling=Resampling.bilinear,
        )
    except RasterioError as exc:
        raise InvalidInputError(f"cannot reproject the DEM onto {target} ({exc})") from None
    a, _, c, _, e, f = (float(v) for v in tuple(transform)[:6])
    cell_m = (a * factor, -e * factor) if unit else (a, -e)
    crs_text = dst_crs.to_string() or dst_crs.to_wkt()
    return Dem(out, cell_size_m=cell_m, origin=(c, f), crs=crs_text, crs_cell_size=(a, -e))

"""Vector obstacles (:func:`rasterize_obstacles`): polygons (buildings, water bodies),
lines (fences, walls) and points (trees, posts) from GeoJSON, GeoPackage, Shapefile or any vector format GDAL
reads, rasterized onto the DEM grid as a boolean obstacle mask.

It needs the ``vector`` extra (``pip install offroad[vector]``: fiona and shapely).
fiona is the reader because it yields GeoJSON-like mappings that
``rasterio.warp.transform_geom`` and ``rasterio.features.rasterize`` take directly
(pyogrio returns WKB that needs shapely for every geometry); shapely does the
buffers. Both are imported only inside it.

How a file becomes a mask:

1. every layer of the file is read (a GeoPackage may hold several); features
   without geometry are skipped;
2. geometries are reprojected from the file's CRS to the DEM's (a file without a
   CRS, such as a Shapefile without ``.prj``, is taken to be in the DEM's CRS);
3. points become discs of radius ``point_radius_m + buffer_m`` and every other
   geometry grows by ``buffer_m`` (metres). On a projected DEM the buffer is taken
   in the DEM's CRS (converted from metres with its linear unit); on a geographic
   DEM (degrees) the geometry is buffered in a local azimuthal equidistant
   projection centred on the DEM, metre-true within the DEM's extent, then
   projected to the DEM's CRS;
4. the result is rasterized with ``all_touched=True``: every cell a polygon, line
   or disc touches is an obstacle.

``cell_size_m`` may only be given for files that carry no cell size of their
own; for the others (``.asc``, georeferenced rasters, a ``.npz`` that stores a
different one) it is an :class:`~offroad.errors.InvalidInputError`.
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any

import numpy as np

from offroad.dem import Dem
from offroad.errors import InvalidInputError, InvalidParameterError

#: Radius of a point obstacle (a tree, a post) when none is given, metres.
DEFAULT_POINT_RADIUS_M = 0.5

#: The message when fiona or shapely is missing.
MISSING_EXTRA = (
    "vector obstacles need fiona and shapely: pip install offroad[vector] (or pip install "
    "fiona shapely)"
)


class MissingExtraError(InvalidInputError):
    """The ``vector`` extra (fiona, shapely) is not installed."""


def _nonnegative_m(name: str, value: float) -> float:
    if not (isinstance(value, int | float) and math.isfinite(value) and value >= 0):
        raise InvalidParameterError(f"{name} must be a finite number >= 0, got {value!r}")
    return float(value)


def rasterize_obstacles(
    dem: Dem,
    path: str | os.PathLike[str],
    buffer_m: float = 0.0,
    point_radius_m: float = DEFAULT_POINT_RADIUS_M,
) -> np.ndarray:
    """The obstacle mask (bool, ``dem.shape``) of the features of a vector file.

    See "Vector obstacles" in the module's docstring for the steps. ``buffer_m`` grows every geometry,
    ``point_radius_m`` is the radius of point features (both metres, >= 0; a point
    of radius 0 marks the cell it lies in).

    Raises:
        MissingExtraError: fiona or shapely is not installed (an InvalidInputError).
        InvalidInputError: unreadable file, a file with a CRS for a DEM without one.
        InvalidParameterError: a negative or non-finite buffer or radius.
    """
    buffer_m = _nonnegative_m("buffer_m", buffer_m)
    point_radius_m = _nonnegative_m("point_radius_m", point_radius_m)
    try:
        import fiona
        import shapely
        from shapely.geometry import mapping, shape
    except ImportError:
        raise MissingExtraError(MISSING_EXTRA) from None
    from rasterio import Affine
    from rasterio.crs import CRS
    from rasterio.features import rasterize
    from rasterio.warp import transform_geom

    p = Path(path)
    dem_crs = None if dem.crs is None else CRS.from_user_input(dem.crs)
    geographic = dem_crs is not None and dem_crs.is_geographic
    if dem_crs is None or geographic:
        unit_m = 1.0
    else:
        unit_m = dem.cell_size_m[0] / dem.crs_cell_size[0]  # metres per CRS unit
    local = None
    if geographic:
        x0, y0, x1, y1 = dem.bounds
        local = CRS.from_proj4(
            f"+proj=aeqd +lat_0={(y0 + y1) / 2:.10f} +lon_0={(x0 + x1) / 2:.10f} "
            "+datum=WGS84 +units=m +no_defs"
        )
    shapes: list[dict[str, Any]] = []
    try:
        layers = fiona.listlayers(p)
        for layer in layers:
            with fiona.open(p, layer=layer) as src:
                src_crs = CRS.from_user_input(src.crs) if src.crs else None
                if src_crs is not None and dem_crs is None:
                    raise InvalidInputError(
                        f"{p}: the features have a CRS ({src_crs.to_string()}) but the DEM "
                        "has none: give a georeferenced DEM"
                    )
                for feature in src:
                    geometry = feature.geometry
                    if geometry is None:
                        continue
                    geom: dict[str, Any] = dict(mapping(shape(geometry)))
                    shapes.extend(
                        _obstacle_shapes(
                            geom,
                            src_crs,
                            dem_crs,
                            local,
                            buffer_m,
                            point_radius_m,
                            unit_m,
                            transform_geom,
                            shapely,
                        )
                    )
    except (fiona.errors.FionaError, OSError, ValueError) as exc:
        raise InvalidInputError(f"{p}: not a readable vector file ({exc})") from None
    mask = np.zeros(dem.shape, dtype=bool)
    if not shapes:
        return mask
    burned = rasterize(
        ((g, 1) for g in shapes),
        out_shape=dem.shape,
        transform=Affine(*dem.transform),
        fill=0,
        all_touched=True,
        dtype="uint8",
    )
    mask |= burned.astype(bool)
    return mask


def _obstacle_shapes(
    geom: dict[str, Any],
    src_crs: Any,
    dem_crs: Any,
    local: Any,
    buffer_m: float,
    point_radius_m: float,
    unit_m: float,
    transform_geom: Any,
    shapely: Any,
) -> list[dict[str, Any]]:
    """One feature's geometry in the DEM's CRS, buffered (points as discs)."""
    from shapely.geometry import mapping, shape

    def to(crs_from: Any, crs_to: Any, g: dict[str, Any]) -> dict[str, Any]:
        if crs_from is None or crs_to is None or crs_from == crs_to:
            return g
        return dict(transform_geom(crs_from, crs_to, g))

    parts = shape(geom)
    pieces = list(parts.geoms) if hasattr(parts, "geoms") else [parts]
    out: list[dict[str, Any]] = []
    for piece in pieces:
        if piece.is_empty:
            continue
        radius = buffer_m + (point_radius_m if piece.geom_type == "Point" else 0.0)
        g = dict(mapping(piece))
        if radius == 0.0:
            out.append(to(src_crs, dem_crs, g))
            continue
        if local is not None:
            metric = shape(to(src_crs if src_crs is not None else dem_crs, local, g))
            grown = shapely.buffer(metric, radius, quad_segs=16)
            out.append(to(local, dem_crs, dict(mapping(grown))))
        else:
            metric = shape(to(src_crs, dem_crs, g))
            grown = shapely.buffer(metric, radius / unit_m, quad_segs=16)
            out.append(dict(mapping(grown)))
    return out

"""The Digital Elevation Model: an elevation grid with its georeferencing (D1).

``H[row, col]`` in metres, row 0 at the top (north), column 0 at the left (west),
as in GeoTIFF. A cell is ``dx`` metres wide and ``dy`` metres tall (not necessarily
equal). ``origin = (x0, y0)`` is the world position of the top-left *corner* of
the grid.

For a DEM in a geographic CRS (degrees), ``cell_size_m`` holds the metric cell
size used for slopes and distances while ``crs_cell_size`` keeps the cell size
in degrees, so that world coordinates, :attr:`Dem.transform` and GeoTIFF output
stay in the CRS's own units (see :func:`offroad.io.load_dem`).

Frames
------
Every conversion between the four frames below is a :class:`Dem` method, and no
other module converts on its own. With ``(dx, dy) = cell_size_m`` (metres),
``(sx, sy) = crs_cell_size`` (CRS units) and ``rows`` the number of rows:

- **cells** ``(row, col)``: grid indices, the centre of cell ``(r, c)`` at
  ``(r, c)`` (fractional indices interpolate linearly).
- **CRS** ``(x, y)``: the DEM's own coordinates (metres, feet or degrees), the
  frame of :class:`~offroad.planning.PlanResult` ``xy`` and of every file
  written; cell ``(r, c)`` has its centre at
  ``x = x0 + (c + 0.5)·sx``, ``y = y0 − (r + 0.5)·sy``
  (:meth:`Dem.cell_to_xy`, :meth:`Dem.xy_to_cell`).
- **local** ``(u, v)``: the core's metric frame, metres from the top-left
  corner, ``u`` east and ``v`` north (so ``v ≤ 0`` on the grid); cell ``(r, c)``
  has its centre at ``u = (c + 0.5)·dx``, ``v = −(r + 0.5)·dy``
  (:meth:`Dem.xy_to_local`, :meth:`Dem.local_to_xy`).
- **plot** ``(p, q)``: the figures' frame, the coordinates a user reads off a
  plot and types back: the CRS ``(x, y)`` when the DEM has a CRS, else the
  cells, ``p`` the column and ``q`` the row (the centre of cell ``(r, c)`` at
  ``(c, r)``, rows growing downwards), so a point read off the figure is a
  ``--start-xy`` or a ``--start row,col`` (:meth:`Dem.cell_to_plot`,
  :meth:`Dem.xy_to_plot`, :attr:`Dem.plot_extent`, :attr:`Dem.plot_labels`,
  :attr:`Dem.plot_aspect`).

The local frame is in metres even when the CRS is in degrees: one cell is
``dx`` by ``dy`` metres.

>>> import numpy as np
>>> dem = Dem(np.zeros((3, 4)), cell_size_m=(2.0, 1.0), origin=(100.0, 50.0))
>>> dem.shape, dem.bounds
((3, 4), (100.0, 47.0, 108.0, 50.0))
>>> dem.cell_to_xy([[0, 0], [2, 3]]).tolist()
[[101.0, 49.5], [107.0, 47.5]]
>>> dem.xy_to_cell([[101.0, 49.5], [107.9, 47.1]]).tolist()
[[0, 0], [2, 3]]
>>> dem.xy_to_local([[101.0, 49.5], [108.0, 47.0]]).tolist()
[[1.0, -0.5], [8.0, -3.0]]
>>> dem.cell_to_plot([[0, 0], [2, 3]]).tolist()
[[0.0, 0.0], [3.0, 2.0]]
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import numpy.typing as npt

from offroad.dem_plot import PlotFrame, _as_pairs
from offroad.errors import InvalidInputError

__all__ = ["Dem"]


def _pair(name: str, value: object, *, scalar_ok: bool = True) -> tuple[float, float]:
    """Reads a pair of numbers (or, if ``scalar_ok``, one number used twice), or raises."""
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        arr = None
    if arr is not None and arr.shape == () and scalar_ok:
        v = float(arr)
        return (v, v)
    if arr is None or arr.shape != (2,):
        what = "a number or a pair of numbers" if scalar_ok else "a pair of numbers"
        raise InvalidInputError(f"{name} must be {what}, got {value!r}")
    return (float(arr[0]), float(arr[1]))


def _positive_pair(name: str, value: float | Sequence[float]) -> tuple[float, float]:
    dx, dy = _pair(name, value)
    if not (math.isfinite(dx) and math.isfinite(dy) and dx > 0 and dy > 0):
        raise InvalidInputError(f"{name} must be finite and positive, got {value!r}")
    return (dx, dy)


class Dem(PlotFrame):
    """An elevation grid in metres with cell size, origin and CRS (D1).

    Args:
        elevation: 2-D array, metres, row 0 north. NaN marks nodata (impassable);
            ±inf is rejected. It is copied into a read-only C-contiguous float64 array.
        cell_size_m: cell size in metres, one number (square cells) or ``(dx, dy)``.
        origin: ``(x0, y0)``, the world coordinates of the top-left corner of the
            grid, in CRS units.
        crs: the coordinate reference system as a string (``"EPSG:32614"``, WKT…)
            or ``None`` for a local metric frame.
        crs_cell_size: the cell size in CRS units when it differs from the metric
            one (degrees for a geographic CRS); ``None`` means ``cell_size_m``.

    Raises:
        InvalidInputError: the elevation is not 2-D, is empty, has one row or one
            column, is all NaN or holds ±inf; a cell size is not finite and
            positive; the origin is not finite.
    """

    __slots__ = ("_cell_size_m", "_crs", "_crs_cell_size", "_elevation", "_origin")

    def __init__(
        self,
        elevation: npt.ArrayLike,
        cell_size_m: float | Sequence[float] = 1.0,
        origin: Sequence[float] = (0.0, 0.0),
        crs: str | None = None,
        *,
        crs_cell_size: float | Sequence[float] | None = None,
    ) -> None:
        try:
            arr = np.array(elevation, dtype=np.float64, order="C", copy=True)
        except (TypeError, ValueError) as exc:
            raise InvalidInputError(f"elevation must be a numeric 2-D array: {exc}") from None
        if arr.ndim != 2:
            raise InvalidInputError(f"elevation must be 2-D, got {arr.ndim}-D shape {arr.shape}")
        if arr.size == 0:
            raise InvalidInputError(f"elevation is empty, shape {arr.shape}")
        if arr.shape[0] < 2 or arr.shape[1] < 2:
            raise InvalidInputError(
                f"elevation needs at least 2 rows and 2 columns, got shape {arr.shape}"
            )
        if np.isinf(arr).any():
            raise InvalidInputError("elevation holds ±inf values; use NaN for nodata")
        if np.isnan(arr).all():
            raise InvalidInputError("elevation is all NaN (nodata everywhere)")
        arr.setflags(write=False)
        self._elevation = arr
        self._cell_size_m = _positive_pair("cell_size_m", cell_size_m)
        self._crs_cell_size = (
            self._cell_size_m
            if crs_cell_size is None
            else _positive_pair("crs_cell_size", crs_cell_size)
        )
        x0, y0 = _pair("origin", origin, scalar_ok=False)
        if not (math.isfinite(x0) and math.isfinite(y0)):
            raise InvalidInputError(f"origin must be a finite pair (x0, y0), got {origin!r}")
        self._origin = (x0, y0)
        if crs is not None and not isinstance(crs, str):
            raise InvalidInputError(f"crs must be a string or None, got {type(crs).__name__}")
        self._crs = crs or None

    @classmethod
    def frame(
        cls,
        shape: tuple[int, int],
        cell_size_m: float | Sequence[float] = 1.0,
        origin: Sequence[float] = (0.0, 0.0),
        crs: str | None = None,
        *,
        crs_cell_size: float | Sequence[float] | None = None,
    ) -> Dem:
        """A Dem of a grid too large to load, for its frames only: every coordinate
        conversion works, its `elevation` is a read-only zero-stride array of NaN (no
        memory), so nothing that reads elevations may be given it.

        >>> d = Dem.frame((40000, 30000), 1.0, (500000.0, 4100000.0), "EPSG:32614")
        >>> d.shape, d.cell_to_xy([(0, 0)]).tolist()
        ((40000, 30000), [[500000.5, 4099999.5]])
        """
        small = cls(np.zeros((2, 2)), cell_size_m, origin, crs, crs_cell_size=crs_cell_size)
        rows, cols = (int(v) for v in shape)
        if rows < 2 or cols < 2:
            raise InvalidInputError(f"a frame needs at least 2 rows and 2 columns, got {shape}")
        small._elevation = np.broadcast_to(np.float64(np.nan), (rows, cols))
        return small

    @property
    def elevation(self) -> np.ndarray:
        """Elevation in metres, float64, C-contiguous, read-only; NaN = nodata."""
        return self._elevation

    @property
    def shape(self) -> tuple[int, int]:
        """``(rows, cols)``."""
        rows, cols = self._elevation.shape
        return (rows, cols)

    @property
    def cell_size_m(self) -> tuple[float, float]:
        """``(dx, dy)`` in metres: the size used for slopes and distances."""
        return self._cell_size_m

    @property
    def crs_cell_size(self) -> tuple[float, float]:
        """``(dx, dy)`` in CRS units (equal to :attr:`cell_size_m` for metric CRSs)."""
        return self._crs_cell_size

    @property
    def origin(self) -> tuple[float, float]:
        """``(x0, y0)``: world coordinates of the grid's top-left corner."""
        return self._origin

    @property
    def crs(self) -> str | None:
        """The CRS string, or ``None`` for a local frame."""
        return self._crs

    @property
    def transform(self) -> tuple[float, float, float, float, float, float]:
        """The affine georeferencing ``(a, b, c, d, e, f)`` in rasterio's order.

        ``x = a·col + b·row + c`` and ``y = d·col + e·row + f`` for the corner
        ``(row, col)``; north-up, so ``b = d = 0`` and ``e < 0``. GDAL's
        geotransform is the same six numbers ordered ``(c, a, b, f, d, e)``.
        """
        sx, sy = self._crs_cell_size
        x0, y0 = self._origin
        return (sx, 0.0, x0, 0.0, -sy, y0)

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """``(left, bottom, right, top)`` of the grid, in CRS units."""
        sx, sy = self._crs_cell_size
        x0, y0 = self._origin
        rows, cols = self.shape
        return (x0, y0 - rows * sy, x0 + cols * sx, y0)

    def cell_to_xy(self, cells: npt.ArrayLike) -> np.ndarray:
        """World coordinates of cell centres.

        Args:
            cells: ``(row, col)`` pairs, shape ``(n, 2)`` or ``(2,)``. Fractional
                indices are allowed and map linearly (the centre of cell ``(r, c)``
                is at ``(r, c)``); indices outside the grid extrapolate.

        Returns:
            float64 ``(x, y)`` pairs with the input's shape, in CRS units.

        Raises:
            InvalidInputError: the shape is not ``(n, 2)``/``(2,)`` or an index is
                not finite.
        """
        rc = _as_pairs("cells", cells)
        sx, sy = self._crs_cell_size
        x0, y0 = self._origin
        out = np.empty_like(rc)
        out[..., 0] = x0 + (rc[..., 1] + 0.5) * sx
        out[..., 1] = y0 - (rc[..., 0] + 0.5) * sy
        return out

    def xy_to_cell(self, xy: npt.ArrayLike, *, clip: bool = False) -> np.ndarray:
        """The cell containing each world point (``floor``, the inverse of D1).

        A cell owns its top and left edges: ``x`` in ``[left, right)`` and
        ``y`` in ``(bottom, top]`` lie inside the grid.

        Args:
            xy: ``(x, y)`` pairs in CRS units, shape ``(n, 2)`` or ``(2,)``.
            clip: when true, points outside the grid snap to the nearest border
                cell instead of raising.

        Returns:
            int64 ``(row, col)`` pairs with the input's shape.

        Raises:
            InvalidInputError: a coordinate is not finite, or (unless ``clip``)
                a point lies outside the grid.
        """
        pts = _as_pairs("xy", xy)
        sx, sy = self._crs_cell_size
        x0, y0 = self._origin
        col = np.floor((pts[..., 0] - x0) / sx)
        row = np.floor((y0 - pts[..., 1]) / sy)
        rows, cols = self.shape
        if clip:
            row = np.clip(row, 0, rows - 1)
            col = np.clip(col, 0, cols - 1)
        else:
            outside = (row < 0) | (row >= rows) | (col < 0) | (col >= cols)
            if outside.any():
                first = pts.reshape(-1, 2)[int(np.flatnonzero(outside.reshape(-1))[0])]
                raise InvalidInputError(
                    f"{int(outside.sum())} point(s) lie outside the DEM bounds {self.bounds}, "
                    f"first ({first[0]}, {first[1]}); pass clip=True to snap them"
                )
        return np.stack([row, col], axis=-1).astype(np.int64)

    def contains_xy(self, xy: npt.ArrayLike) -> np.ndarray:
        """Whether each CRS point lies on the grid (the cells of :meth:`xy_to_cell`:
        ``x`` in ``[left, right)``, ``y`` in ``(bottom, top]``); non-finite points
        are outside.

        >>> import numpy as np
        >>> Dem(np.zeros((3, 4)), origin=(100.0, 50.0)).contains_xy(
        ...     [[100.0, 50.0], [103.9, 47.1], [104.0, 48.0], [99.9, 48.0]]).tolist()
        [True, True, False, False]

        Args:
            xy: ``(x, y)`` pairs in CRS units, shape ``(n, 2)`` or ``(2,)``.

        Returns:
            bool array of shape ``(n,)`` (or a 0-d array for one pair).
        """
        pts = np.asarray(xy, dtype=np.float64)
        if not ((pts.ndim == 2 and pts.shape[1] == 2) or pts.shape == (2,)):
            raise InvalidInputError(f"xy must have shape (n, 2) or (2,), got {pts.shape}")
        sx, sy = self._crs_cell_size
        x0, y0 = self._origin
        with np.errstate(invalid="ignore"):
            col = np.floor((pts[..., 0] - x0) / sx)
            row = np.floor((y0 - pts[..., 1]) / sy)
        rows, cols = self.shape
        return (
            np.isfinite(col)
            & np.isfinite(row)
            & (row >= 0)
            & (row < rows)
            & (col >= 0)
            & (col < cols)
        )

    def xy_to_local(self, xy: npt.ArrayLike) -> np.ndarray:
        """CRS ``(x, y)`` → the core's local metric frame (metres from the top-left
        corner, ``y`` up; see the module docstring). Points outside the grid map
        linearly.

        >>> import numpy as np
        >>> geo = Dem(np.zeros((2, 2)), cell_size_m=(90.0, 110.0), origin=(10.0, 45.0),
        ...           crs="EPSG:4326", crs_cell_size=0.001)
        >>> geo.xy_to_local([[10.0015, 44.9995]]).round(9).tolist()
        [[135.0, -55.0]]

        Args:
            xy: ``(x, y)`` pairs in CRS units, shape ``(n, 2)`` or ``(2,)``.

        Returns:
            float64 ``(u, v)`` metres with the input's shape, C-contiguous.

        Raises:
            InvalidInputError: the shape is not ``(n, 2)``/``(2,)`` or a
                coordinate is not finite.
        """
        pts = _as_pairs("xy", xy)
        (dx, dy), (sx, sy) = self._cell_size_m, self._crs_cell_size
        x0, y0 = self._origin
        out = np.empty_like(pts)
        out[..., 0] = (pts[..., 0] - x0) * (dx / sx)
        out[..., 1] = (pts[..., 1] - y0) * (dy / sy)
        return out

    def local_to_xy(self, local: npt.ArrayLike) -> np.ndarray:
        """The core's local metric frame → CRS ``(x, y)``; the inverse of
        :meth:`xy_to_local`.

        >>> import numpy as np
        >>> Dem(np.zeros((3, 4)), cell_size_m=2.0, origin=(100.0, 50.0)).local_to_xy(
        ...     [[1.0, -1.0], [8.0, -6.0]]).tolist()
        [[101.0, 49.0], [108.0, 44.0]]

        Args:
            local: ``(u, v)`` metres, shape ``(n, 2)`` or ``(2,)``.

        Returns:
            float64 ``(x, y)`` pairs in CRS units with the input's shape.

        Raises:
            InvalidInputError: the shape is not ``(n, 2)``/``(2,)`` or a
                coordinate is not finite.
        """
        uv = _as_pairs("local", local)
        (dx, dy), (sx, sy) = self._cell_size_m, self._crs_cell_size
        x0, y0 = self._origin
        out = np.empty_like(uv)
        out[..., 0] = x0 + uv[..., 0] * (sx / dx)
        out[..., 1] = y0 + uv[..., 1] * (sy / dy)
        return out

    def __repr__(self) -> str:
        rows, cols = self.shape
        dx, dy = self._cell_size_m
        finite = self._elevation[np.isfinite(self._elevation)]
        return (
            f"Dem({rows}×{cols}, cell_size_m=({dx:g}, {dy:g}), origin={self._origin}, "
            f"crs={self._crs!r}, elevation {finite.min():g}…{finite.max():g} m)"
        )

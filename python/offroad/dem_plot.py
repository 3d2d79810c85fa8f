"""The plot frame of a `Dem` (see :mod:`offroad.dem`): the coordinates a user reads
off a figure and types back (the CRS ``(x, y)``, or ``(col, row)`` without a CRS), as
the methods of :class:`PlotFrame`, which `Dem` inherits; and the pairs check the
frame conversions share.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

from offroad.errors import InvalidInputError

__all__ = ["PlotFrame"]


class PlotFrame:
    """The plot-frame methods of :class:`offroad.Dem` (one class, split by job)."""

    __slots__ = ()

    if TYPE_CHECKING:
        _crs: str | None
        _cell_size_m: tuple[float, float]
        _crs_cell_size: tuple[float, float]
        _origin: tuple[float, float]

        @property
        def shape(self) -> tuple[int, int]: ...
        @property
        def bounds(self) -> tuple[float, float, float, float]: ...
        def cell_to_xy(self, cells: npt.ArrayLike) -> np.ndarray: ...

    @property
    def plot_extent(self) -> tuple[float, float, float, float]:
        """``(left, right, bottom, top)`` of the grid in the plot frame, matplotlib's
        ``imshow`` extent order (draw with ``origin="upper"``): the CRS bounds, or
        ``(-0.5, cols − 0.5, rows − 0.5, -0.5)`` in cells (rows downwards).

        >>> import numpy as np
        >>> from offroad.dem import Dem
        >>> Dem(np.zeros((3, 4)), cell_size_m=(2.0, 1.0)).plot_extent
        (-0.5, 3.5, 2.5, -0.5)
        >>> Dem(np.zeros((3, 4)), origin=(10.0, 20.0), crs="EPSG:32614").plot_extent
        (10.0, 14.0, 17.0, 20.0)
        """
        rows, cols = self.shape
        if self._crs is None:
            return (-0.5, cols - 0.5, rows - 0.5, -0.5)
        left, bottom, right, top = self.bounds
        return (left, right, bottom, top)

    @property
    def plot_labels(self) -> tuple[str, str]:
        """The axis labels of the plot frame: longitude and latitude (degrees) for a
        geographic CRS, ``x``/``y`` with the CRS for a projected one, else column
        and row.

        >>> import numpy as np
        >>> from offroad.dem import Dem
        >>> Dem(np.zeros((2, 2))).plot_labels
        ('column', 'row')
        >>> Dem(np.zeros((2, 2)), crs="EPSG:32614").plot_labels
        ('x (EPSG:32614)', 'y (EPSG:32614)')
        """
        if self._crs is None:
            return ("column", "row")
        if self._is_degrees():
            return ("longitude (°)", "latitude (°)")
        name = self._crs if len(self._crs) <= 40 else "CRS units"
        return (f"x ({name})", f"y ({name})")

    @property
    def plot_aspect(self) -> float:
        """Data aspect ratio of the plot frame (matplotlib's ``set_aspect``): metres
        per plot unit up over metres per plot unit across, so the map is drawn
        true to scale (``1/cos φ`` on a geographic DEM).

        >>> import numpy as np
        >>> from offroad.dem import Dem
        >>> Dem(np.zeros((2, 2)), cell_size_m=(2.0, 3.0)).plot_aspect
        1.5
        """
        (dx, dy), (sx, sy) = self._cell_size_m, self._crs_cell_size
        if self._crs is None:
            return dy / dx
        return (dy / sy) / (dx / sx)

    def _is_degrees(self) -> bool:
        """A geographic DEM: CRS cell size in degrees (metre size differs by far)."""
        (dx, _), (sx, _) = self._cell_size_m, self._crs_cell_size
        return self._crs is not None and dx / sx > 1000.0

    def cell_to_plot(self, cells: npt.ArrayLike) -> np.ndarray:
        """Cell centres ``(row, col)`` → the plot frame (the CRS ``(x, y)``, or
        ``(col, row)`` without a CRS; see the module docstring); fractional indices
        map linearly.

        >>> import numpy as np
        >>> from offroad.dem import Dem
        >>> Dem(np.zeros((4, 3))).cell_to_plot([[0, 0], [3, 2]]).tolist()
        [[0.0, 0.0], [2.0, 3.0]]
        >>> Dem(np.zeros((4, 3)), origin=(10.0, 4.0), crs="EPSG:3857").cell_to_plot([[3, 2]]).tolist()
        [[12.5, 0.5]]

        Args:
            cells: ``(row, col)`` pairs, shape ``(n, 2)`` or ``(2,)``.

        Returns:
            float64 ``(p, q)`` pairs with the input's shape.

        Raises:
            InvalidInputError: the shape is not ``(n, 2)``/``(2,)`` or an index
                is not finite.
        """
        rc = _as_pairs("cells", cells)
        if self._crs is not None:
            return self.cell_to_xy(rc)
        return np.ascontiguousarray(rc[..., ::-1])

    def xy_to_plot(self, xy: npt.ArrayLike) -> np.ndarray:
        """CRS ``(x, y)`` (a smoothed path, a route) → the plot frame: the same
        point with a CRS, else its fractional ``(col, row)``.

        >>> import numpy as np
        >>> from offroad.dem import Dem
        >>> dem = Dem(np.zeros((4, 3)), cell_size_m=2.0, origin=(100.0, 50.0))
        >>> dem.xy_to_plot([[101.0, 49.0], [105.0, 43.0]]).tolist()
        [[0.0, 0.0], [2.0, 3.0]]

        Args:
            xy: ``(x, y)`` pairs in CRS units, shape ``(n, 2)`` or ``(2,)``.

        Returns:
            float64 ``(p, q)`` pairs with the input's shape.

        Raises:
            InvalidInputError: the shape is not ``(n, 2)``/``(2,)`` or a
                coordinate is not finite.
        """
        pts = _as_pairs("xy", xy)
        if self._crs is not None:
            return pts
        sx, sy = self._crs_cell_size
        x0, y0 = self._origin
        out = np.empty_like(pts)
        out[..., 0] = (pts[..., 0] - x0) / sx - 0.5
        out[..., 1] = (y0 - pts[..., 1]) / sy - 0.5
        return out


def _as_pairs(name: str, value: npt.ArrayLike) -> np.ndarray:
    """``value`` as a float64 array of shape ``(n, 2)`` or ``(2,)``, all finite."""
    try:
        arr = np.array(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise InvalidInputError(f"{name} must be numeric (n, 2) pairs") from None
    if not ((arr.ndim == 2 and arr.shape[1] == 2) or arr.shape == (2,)):
        raise InvalidInputError(f"{name} must have shape (n, 2) or (2,), got {arr.shape}")
    if not np.isfinite(arr).all():
        raise InvalidInputError(f"{name} holds non-finite values")
    return arr

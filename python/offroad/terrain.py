"""`Terrain`: every layer of the paper's cost model, computed by the Rust core.

>>> import numpy as np
>>> from offroad import Dem, Terrain
>>> ramp = np.tile(np.arange(5.0) * 0.1, (5, 1))   # 10 % slope towards the east
>>> t = Terrain(Dem(ramp, cell_size_m=1.0))
>>> round(float(t.slope_percent[2, 2]), 6)
10.0
>>> bool(t.impassable.any())
False
"""

from __future__ import annotations

import time
from typing import TYPE_CHECKING

import numpy as np

from offroad import _core, fit
from offroad.config import CostParams
from offroad.dem import Dem
from offroad.errors import InvalidInputError, InvalidParameterError, TooLargeError

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

#: The layers a Terrain holds, in the order of the paper (all of `dem.shape`).
LAYER_NAMES: tuple[str, ...] = (
    "elevation",
    "slope_percent",
    "theta",
    "impassable",
    "surface",
    "rolling_resistance",
    "surface_cost",
    "slope_penalty",
    "sigma",
    "roughness",
    "undulating",
    "potential",
)


def _as_grid(
    name: str, array: ArrayLike | None, shape: tuple[int, int], dtype: type
) -> np.ndarray | None:
    if array is None:
        return None
    a = np.asarray(array)
    if a.shape != shape:
        raise InvalidInputError(f"{name} has shape {a.shape} but the DEM has shape {shape}")
    if dtype is np.uint8:
        if not np.issubdtype(a.dtype, np.integer):
            if not np.all(np.isfinite(a)) or np.any(a != np.round(a)):
                raise InvalidInputError(f"{name} must hold integer surface codes")
        if a.size and (a.min() < 0 or a.max() > 255):
            raise InvalidInputError(f"{name} codes must lie in 0..255, got {a.min()}..{a.max()}")
    elif dtype is np.bool_ and a.dtype != np.bool_:
        if not np.issubdtype(a.dtype, np.number) or not np.all(np.isin(a, (0, 1))):
            raise InvalidInputError(f"{name} must be a boolean mask (or 0/1)")
    return np.ascontiguousarray(a, dtype=dtype)


class Terrain:
    """The terrain layers of a DEM (paper Sec. 2, D1-D6).

    Parameters
    ----------
    dem:
        An `offroad.Dem` (or a 2-D array, taken as 1 m cells).
    surface:
        Surface class codes per cell (0-5 of Table 1, 6 water, 7 obstacle);
        default: `params.default_surface` everywhere.
    rolling_resistance:
        `f_r` per cell; default: sampled inside each class's range from `seed`.
    obstacles:
        Boolean mask of rigid obstacles (impassable).
    params:
        The cost model's parameters.
    seed:
        Seed of the sampled `f_r`.
    memory_budget_gb:
        Refuse (`TooLargeError`, before allocating) a DEM whose layers the core
        estimates to need more than this many GiB; `None` = no budget.

    Every layer is a read-only numpy array of `dem.shape`: see `LAYER_NAMES`.
    """

    def __init__(
        self,
        dem: Dem | ArrayLike,
        surface: ArrayLike | None = None,
        rolling_resistance: ArrayLike | None = None,
        obstacles: ArrayLike | None = None,
        params: CostParams | None = None,
        seed: int = 0,
        *,
        memory_budget_gb: float | None = None,
    ) -> None:
        if not isinstance(dem, Dem):
            dem = Dem(np.asarray(dem, dtype=np.float64))
        params = CostParams() if params is None else params
        if not isinstance(params, CostParams):
            raise InvalidInputError(
                f"params must be an offroad.CostParams, got {type(params).__name__}"
            )
        if not isinstance(seed, int | np.integer) or not 0 <= int(seed) < 2**64:
            raise InvalidInputError(f"seed must be an integer in [0, 2**64), got {seed!r}")
        rows, cols = dem.shape
        if memory_budget_gb is not None:
            if not (isinstance(memory_budget_gb, int | float) and memory_budget_gb > 0):
                raise InvalidParameterError(
                    f"memory_budget_gb must be a number > 0, got {memory_budget_gb!r}"
                )
            need = _core.terrain_bytes_estimate(rows, cols)
            if need > memory_budget_gb * 2**30:
                raise TooLargeError(
                    f"a {rows} x {cols} DEM needs about {need / 2**30:.1f} GiB to build its "
                    f"layers, over the memory budget of {memory_budget_gb:.1f} GiB"
                )
        shape = (rows, cols)
        t0 = time.perf_counter()
        layers = _core.build_terrain(
            dem.elevation,
            (float(dem.cell_size_m[0]), float(dem.cell_size_m[1])),
            params,
            int(seed),
            surface=_as_grid("surface", surface, shape, np.uint8),
            rolling_resistance=_as_grid(
                "rolling_resistance", rolling_resistance, shape, np.float64
            ),
            obstacles=_as_grid("obstacles", obstacles, shape, np.bool_),
        )
        #: Wall time of the layer construction in the core, milliseconds.
        self.build_time_ms: float = (time.perf_counter() - t0) * 1e3
        self.dem = dem
        self.params = params
        self.seed = int(seed)
        self._layers: dict[str, np.ndarray] = {"elevation": dem.elevation}
        for name, a in layers.items():
            assert isinstance(a, np.ndarray)
            a.setflags(write=False)
            self._layers[name] = a
        fit.check_terrain(self)  # FitWarning: settings that do not fit the cell size

    # The layers, as properties so they are documented and read-only.
    @property
    def shape(self) -> tuple[int, int]:
        """(rows, cols) of the DEM."""
        return self.dem.shape

    @property
    def cell_size_m(self) -> tuple[float, float]:
        """(dx, dy) in metres."""
        return self.dem.cell_size_m

    @property
    def elevation(self) -> np.ndarray:
        """Elevation in metres (NaN = nodata)."""
        return self._layers["elevation"]

    @property
    def slope_percent(self) -> np.ndarray:
        """Slope S = 100·sqrt(fx² + fy²), percent (Eq. 5)."""
        return self._layers["slope_percent"]

    @property
    def theta(self) -> np.ndarray:
        """Slope angle θ = atan(sqrt(fx² + fy²)), radians (Eq. 4)."""
        return self._layers["theta"]

    @property
    def impassable(self) -> np.ndarray:
        """Obstacles ∪ water ∪ slope > max gradeability ∪ nodata (bool)."""
        return self._layers["impassable"]

    @property
    def surface(self) -> np.ndarray:
        """Surface class codes (uint8; 6 water, 7 obstacle)."""
        return self._layers["surface"]

    @property
    def rolling_resistance(self) -> np.ndarray:
        """Rolling resistance coefficient f_r (NaN on water and obstacle codes)."""
        return self._layers["rolling_resistance"]

    @property
    def surface_cost(self) -> np.ndarray:
        """Surface passage cost P_surface = C·f_r (Eq. 7)."""
        return self._layers["surface_cost"]

    @property
    def slope_penalty(self) -> np.ndarray:
        """Uphill slope penalty k0 of each cell's class (Eq. 6, Table 1)."""
        return self._layers["slope_penalty"]

    @property
    def sigma(self) -> np.ndarray:
        """Population standard deviation of the 3×3 window, metres (D5)."""
        return self._layers["sigma"]

    @property
    def roughness(self) -> np.ndarray:
        """Residual standard deviation of a plane fitted to the 3×3 window, metres."""
        return self._layers["roughness"]

    @property
    def undulating(self) -> np.ndarray:
        """Passable cells whose undulation measure exceeds T (bool)."""
        return self._layers["undulating"]

    @property
    def potential(self) -> np.ndarray:
        """Repulsive potential P(n) of Eq. 8 (D6)."""
        return self._layers["potential"]

    def layer(self, name: str) -> np.ndarray:
        """A layer by name (one of `LAYER_NAMES`)."""
        if name not in self._layers:
            raise InvalidInputError(
                f"unknown layer '{name}'; choose one of: {', '.join(LAYER_NAMES)}"
            )
        return self._layers[name]

    def __repr__(self) -> str:
        r, c = self.shape
        dx, dy = self.cell_size_m
        return (
            f"Terrain({r} x {c} cells of {dx:g} x {dy:g} m, "
            f"{self.impassable.mean():.1%} impassable, {self.undulating.mean():.1%} undulating)"
        )

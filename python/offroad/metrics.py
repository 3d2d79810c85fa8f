"""Honest metrics for any path, grid or smoothed (D13; docs/metrics.md).

>>> import offroad
>>> sc = offroad.scenarios.paper(50)
>>> r = offroad.plan(sc.terrain, sc.start, sc.goal, planner="astar-3d")
>>> m = offroad.evaluate(sc.terrain, r)
>>> m.max_turn_deg in (0.0, 45.0, 90.0, 135.0)
True
"""

from __future__ import annotations

import dataclasses
import warnings
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from offroad import _core
from offroad.config import Vehicle
from offroad.errors import InvalidInputError
from offroad.planning import PlanResult
from offroad.smoothing import SmoothedPath, path_cells

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

    from offroad.terrain import Terrain


@dataclass(frozen=True)
class PathMetrics:
    """The metrics of one path. See docs/metrics.md for how each is computed."""

    length_2d_m: float
    length_3d_m: float
    max_slope_percent: float
    max_turn_deg: float
    max_curvature: float
    max_steering_deg: float
    terrain_cost: float
    cost_j: float
    risk: float
    min_clearance_m: float
    max_pitch_up_percent: float
    max_pitch_down_percent: float
    max_roll_percent: float
    profile_s: np.ndarray
    profile_kappa: np.ndarray

    @property
    def cost_J(self) -> float:  # the pre-0.2 name, kept for one release
        """Deprecated alias of `cost_j` (removed in the next release)."""
        warnings.warn("cost_J is deprecated; use cost_j", DeprecationWarning, stacklevel=2)
        return self.cost_j

    def as_dict(self, profile: bool = False) -> dict[str, Any]:
        """The scalar metrics as plain floats (and the κ(s) profile when asked)."""
        d = {
            f.name: float(getattr(self, f.name))
            for f in dataclasses.fields(self)
            if f.name not in ("profile_s", "profile_kappa")
        }
        if profile:
            d["profile_s"] = self.profile_s.tolist()
            d["profile_kappa"] = self.profile_kappa.tolist()
        return d


def evaluate(
    terrain: Terrain,
    path: PlanResult | SmoothedPath,
    vehicle: Vehicle | None = None,
    risk_weight: float = 0.0,
) -> PathMetrics:
    """Metrics of a planned path (a `PlanResult`: its grid cells) or a smoothed
    one (a `SmoothedPath`: its dense samples). For bare arrays say what they hold:
    `evaluate_cells` for (row, col) cells, `evaluate_xy` for CRS points."""
    if isinstance(path, SmoothedPath):
        return evaluate_xy(terrain, path.xy, vehicle, risk_weight)
    if isinstance(path, PlanResult):
        return evaluate_cells(terrain, path.cells, vehicle, risk_weight)
    a = np.asarray(path)
    if a.ndim == 2 and a.shape[1:] == (2,) and len(a) > 0:
        # Before 0.2 a bare array was read as cells or points from its dtype.
        kind, call = (
            ("cells", evaluate_cells) if np.issubdtype(a.dtype, np.integer) else ("xy", evaluate_xy)
        )
        warnings.warn(
            f"evaluate() on a bare array is deprecated; call evaluate_{kind}(terrain, ...)",
            DeprecationWarning,
            stacklevel=2,
        )
        return call(terrain, a, vehicle, risk_weight)
    raise InvalidInputError(
        f"evaluate() takes a PlanResult or a SmoothedPath, got {type(path).__name__}; "
        "use evaluate_cells for (row, col) cells or evaluate_xy for CRS points"
    )


def evaluate_cells(
    terrain: Terrain,
    cells: ArrayLike,
    vehicle: Vehicle | None = None,
    risk_weight: float = 0.0,
) -> PathMetrics:
    """Metrics of the grid polyline through the centres of `cells` (n×2 integer
    (row, col)), each move costed as the planners cost it.

    >>> import numpy as np, offroad
    >>> sc = offroad.scenarios.paper(50)
    >>> m = evaluate_cells(sc.terrain, np.array([sc.start, (6, 6)]))
    >>> round(m.length_2d_m, 6)
    1.414214
    """
    vehicle = Vehicle() if vehicle is None else vehicle
    c = path_cells(cells)
    return PathMetrics(**_core.evaluate_cells(terrain, c, vehicle, float(risk_weight)))


def evaluate_xy(
    terrain: Terrain,
    xy: ArrayLike,
    vehicle: Vehicle | None = None,
    risk_weight: float = 0.0,
) -> PathMetrics:
    """Metrics of the polyline through `xy` (n×2 points in the DEM's CRS), e.g. the
    samples of a smoothed path or a route drawn by hand."""
    vehicle = Vehicle() if vehicle is None else vehicle
    pts = np.asarray(xy)
    if pts.ndim != 2 or pts.shape[1:] != (2,) or len(pts) == 0:
        raise InvalidInputError(f"xy must be a non-empty n x 2 array, got shape {pts.shape}")
    if not np.issubdtype(pts.dtype, np.number) or not np.all(np.isfinite(pts)):
        raise InvalidInputError("path points must be finite numbers")
    local = np.ascontiguousarray(terrain.dem.xy_to_local(pts.astype(np.float64)))
    return PathMetrics(**_core.evaluate_points(terrain, local, vehicle, float(risk_weight)))

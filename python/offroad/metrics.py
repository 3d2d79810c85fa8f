"""Honest metrics for any path, grid or smoothed (DESIGN D13; docs/metrics.md).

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
from offroad.errors import InvalidInputError

if TYPE_CHECKING:
    from offroad.config import Vehicle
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
    profile_s: np.ndarray
    profile_kappa: np.ndarray

    @property
    def cost_J(self) -> float:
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
    terrain: Terrain, path: Any, vehicle: Vehicle | None = None, risk_weight: float = 0.0
) -> PathMetrics:
    """Metrics of `path`: a PlanResult, a SmoothedPath, an n×2 integer array of
    (row, col) cells, or an n×2 float array of world (x, y) points."""
    from offroad.config import Vehicle as _Vehicle
    from offroad.smoothing import SmoothedPath, world_to_local

    vehicle = _Vehicle() if vehicle is None else vehicle
    t = terrain
    if isinstance(path, SmoothedPath):
        points = path.xy
    elif hasattr(path, "cells"):
        points = None
        cells = np.ascontiguousarray(path.cells, dtype=np.int64)
    else:
        a = np.asarray(path)
        if a.ndim != 2 or a.shape[1] != 2 or len(a) == 0:
            raise InvalidInputError(f"a path must be a non-empty n x 2 array, got shape {a.shape}")
        if np.issubdtype(a.dtype, np.integer):
            points = None
            cells = np.ascontiguousarray(a, dtype=np.int64)
        else:
            points = a
    if points is None:
        raw = _core.evaluate_cells(t, cells, vehicle, float(risk_weight))
    else:
        pts = np.asarray(points, dtype=np.float64)
        if not np.all(np.isfinite(pts)):
            raise InvalidInputError("path points must be finite")
        local = world_to_local(t.dem, pts)
        raw = _core.evaluate_points(t, local, vehicle, float(risk_weight))
    return PathMetrics(**raw)

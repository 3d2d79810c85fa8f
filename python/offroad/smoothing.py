"""From a grid path to a drivable one: node filtering (D11) and curvature-bounded
smoothing (D12: the paper's cubic Bézier, or a curvature-continuous G2 blend).

>>> import offroad
>>> sc = offroad.scenarios.paper(50)
>>> r = offroad.plan(sc.terrain, sc.start, sc.goal)
>>> sp = offroad.smooth(sc.terrain, r)
>>> bool(sp.feasible) == (len(sp.violations) == 0)
True
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Literal, get_args

import numpy as np

from offroad import _core
from offroad.config import Vehicle
from offroad.errors import InvalidInputError

if TYPE_CHECKING:
    from offroad.terrain import Terrain

#: A smoother name (for type checkers).
SmootherName = Literal["bezier", "g2"]
#: The smoother names.
SMOOTHERS: tuple[SmootherName, ...] = get_args(SmootherName)
#: The smoother used when none is named: the curvature-continuous G2 blend, which keeps
#: the `optimal` path's J within +8.5 % on every paper map (median +1.8 %) where the
#: paper's Bézier cubic costs up to +28 % (docs/smoothing.md, "What smoothing costs");
#: `offroad paper` names ``"bezier"`` to reproduce the paper.
DEFAULT_SMOOTHER: SmootherName = "g2"


#: The default of the deprecated `clearance_cells` (0.1 had it; it has no effect).
_CLEARANCE_CELLS = 1.0


def _warn_clearance_cells(owner: str, value: float) -> None:
    if value != _CLEARANCE_CELLS:
        warnings.warn(
            f"{owner}.clearance_cells is deprecated and has no effect: the clearance is the "
            "vehicle's footprint, Vehicle.width_m / 2 + Vehicle.safety_distance_m metres "
            "from the edges of impassable cells",
            DeprecationWarning,
            stacklevel=4,
        )


#: The default of the deprecated `cost_step_cells` (0.1 sampled the cost with it).
_COST_STEP_CELLS = 0.25


def _warn_cost_step_cells(value: float) -> None:
    if value != _COST_STEP_CELLS:
        warnings.warn(
            "FilterParams.cost_step_cells is deprecated and has no effect: the cost of a "
            "segment is integrated exactly over the cells it crosses (docs/design.md, D4)",
            DeprecationWarning,
            stacklevel=4,
        )


@dataclass(frozen=True)
class FilterParams:
    """Node filtering (D11): cost ratio and an optional extra hard turn limit in degrees
    (None = off; the turn test itself is kinematic, see docs/smoothing.md). The
    clearance of test 2 is the vehicle's footprint (`Vehicle.required_clearance_m`);
    `clearance_cells` and `cost_step_cells` (the sampling step of the cost before it was
    integrated exactly) are deprecated and have no effect (a non-default value warns)."""

    clearance_cells: float = 1.0
    cost_ratio_max: float = 1.5
    max_turn_deg: float | None = None
    cost_step_cells: float = 0.25

    def __post_init__(self) -> None:
        _core.validate_filter_params(self)
        _warn_clearance_cells("FilterParams", self.clearance_cells)
        _warn_cost_step_cells(self.cost_step_cells)


@dataclass(frozen=True)
class SmoothParams:
    """Smoothing (D12): sample spacing, the schedule of α0 = β0 (start, step, minimum),
    the allowed cost ratio against the polyline, the first G2 blend's curvature
    fraction, and whether to repair corners no smoother could blend. The whole
    curve, between samples too, keeps the vehicle's footprint clearance
    (`Vehicle.required_clearance_m`) and `|κ| ≤ κ_max`; `clearance_cells` is
    deprecated and has no effect (a non-default value warns).

    `sample_spacing_m` is the largest distance between consecutive samples;
    `None` (the default) = automatic, a quarter of the smaller cell side,
    `min(dx, dy) / 4` (:func:`auto_sample_spacing_m`; before 0.2.0: 0.1 m on every
    map). Curves are sampled closer, so that the tangent turns by at most 2°
    between samples (:data:`MAX_TURN_PER_SAMPLE_DEG`). See docs/smoothing.md,
    "Sample spacing"."""

    sample_spacing_m: float | None = None
    alpha_start: float = 0.4
    alpha_step: float = 0.05
    alpha_min: float = 0.1
    clearance_cells: float = 1.0
    cost_ratio_max: float = 1.5
    g2_start_kappa_fraction: float = 0.5
    repair_corners: bool = True

    def __post_init__(self) -> None:
        _core.validate_smooth_params(self)
        _warn_clearance_cells("SmoothParams", self.clearance_cells)

    def spacing_for(self, cell_size_m: tuple[float, float]) -> float:
        """The spacing on cells of `cell_size_m = (dx, dy)` metres: `sample_spacing_m`,
        or :func:`auto_sample_spacing_m` when it is None."""
        if self.sample_spacing_m is not None:
            return float(self.sample_spacing_m)
        return auto_sample_spacing_m(cell_size_m)


#: Largest turn of the tangent between consecutive samples of a curve, degrees (the
#: core's `MAX_TURN_PER_SAMPLE_RAD`): a curve of radius R is sampled at most R·2°
#: apart, 0.23 m on the tightest curve of the default vehicle (R = 1/0.15 m).
MAX_TURN_PER_SAMPLE_DEG = 2.0


def auto_sample_spacing_m(cell_size_m: tuple[float, float]) -> float:
    """The automatic `SmoothParams.sample_spacing_m`: a quarter of the smaller cell side.

    Every check holds between samples whatever the spacing (docs/smoothing.md), and
    curves get closer samples by their own bending; the spacing decides how finely the
    written route resolves the map along straight runs: four samples per cell, so the
    output grows with the number of cells the route crosses, not its length in metres.
    The core applies the same rule (`offroad_core::smooth::auto_sample_spacing_m`).

    >>> auto_sample_spacing_m((1.0, 1.0)), auto_sample_spacing_m((30.0, 20.0))
    (0.25, 5.0)
    """
    dx, dy = (float(v) for v in cell_size_m)
    return 0.25 * min(dx, dy)


@dataclass(frozen=True)
class Violation:
    """One failed check at one sample: kind is curvature, clearance, cost or collision."""

    sample: int
    kind: str
    value: float
    limit: float


@dataclass
class SmoothedPath:
    """Samples of the smoothed path, at most `sample_spacing_m` apart (the spacing
    used: `SmoothParams.sample_spacing_m` or the automatic one), closer on curves.

    `xy` is m×2 in the DEM's world coordinates, `z` bilinear on the DEM,
    `heading` in radians (0 = east, counter-clockwise), `curvature` signed 1/m,
    `s` the arc length in metres. `feasible` is true only when the curve passes
    every check, at and between its samples; otherwise `violations` lists them
    (each at the sample that ends the stretch where it was found).
    """

    smoother: SmootherName
    xy: np.ndarray
    z: np.ndarray
    heading: np.ndarray
    curvature: np.ndarray
    s: np.ndarray
    key_cells: np.ndarray
    feasible: bool
    violations: list[Violation] = field(default_factory=list)
    filter_time_ms: float = 0.0
    smooth_time_ms: float = 0.0
    sample_spacing_m: float | None = None

    @property
    def length_m(self) -> float:
        """Arc length of the smoothed path, metres."""
        return float(self.s[-1]) if len(self.s) else 0.0

    def __repr__(self) -> str:
        return (
            f"SmoothedPath({self.smoother}: {len(self.s)} samples, {self.length_m:.2f} m, "
            f"max |κ| {np.abs(self.curvature).max(initial=0.0):.4f} 1/m, "
            f"{len(self.key_cells)} key cells, feasible={self.feasible})"
        )


def path_cells(path: Any) -> np.ndarray:
    """The n×2 int64 cells of a PlanResult or an array of (row, col)."""
    cells = getattr(path, "cells", path)
    a = np.asarray(cells)
    if a.ndim != 2 or a.shape[1] != 2 or len(a) == 0:
        raise InvalidInputError(
            f"a path must be a non-empty n x 2 array of (row, col) cells, got shape {a.shape}"
        )
    if not np.issubdtype(a.dtype, np.integer):
        if not np.all(np.isfinite(a)) or np.any(a != np.round(a)):
            raise InvalidInputError("path cells must be integers (row, col)")
    return np.ascontiguousarray(a, dtype=np.int64)


def smooth(
    terrain: Terrain,
    result: Any,
    vehicle: Vehicle | None = None,
    smoother: SmootherName = DEFAULT_SMOOTHER,
    filter_params: FilterParams | None = None,
    smooth_params: SmoothParams | None = None,
) -> SmoothedPath:
    """Filters and smooths a grid path (a `PlanResult` or n×2 cells) on `terrain`;
    `smooth_params.sample_spacing_m = None` (the default) samples at
    :func:`auto_sample_spacing_m` of the terrain's cells."""
    vehicle = Vehicle() if vehicle is None else vehicle
    filter_params = FilterParams() if filter_params is None else filter_params
    smooth_params = SmoothParams() if smooth_params is None else smooth_params
    cells = path_cells(result)
    t = terrain
    raw = _core.smooth_path(t, cells, vehicle, smoother, filter_params, smooth_params)
    xy = t.dem.local_to_xy(np.column_stack([raw["x"], raw["y"]]))
    return SmoothedPath(
        smoother=smoother,
        xy=xy,
        z=raw["z"],
        heading=raw["heading"],
        curvature=raw["curvature"],
        s=raw["s"],
        key_cells=raw["key_cells"],
        feasible=bool(raw["feasible"]),
        violations=[
            Violation(int(i), str(k), float(v), float(lim)) for i, k, v, lim in raw["violations"]
        ],
        filter_time_ms=float(raw["filter_time_ms"]),
        smooth_time_ms=float(raw["smooth_time_ms"]),
        # The spacing the core used (the stub's RawSmoothed lacks this key so far).
        sample_spacing_m=float(raw["sample_spacing_m"]),
    )

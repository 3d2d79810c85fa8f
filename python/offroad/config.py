"""Configuration as plain data: frozen dataclasses with the field names of the
Rust structs (`offroad_core::params`). Values are checked by the core's own
validation at construction, so Python and Rust accept exactly the same values.

>>> from offroad import CostParams, Vehicle
>>> CostParams().max_gradeability_percent
40.0
>>> Vehicle(width_m=2.5).width_m
2.5
"""

from __future__ import annotations

from dataclasses import dataclass, field

from offroad import _core

#: Surface code of open water (impassable).
WATER_CODE = 6
#: Surface code of a rigid obstacle such as a tree block (impassable).
OBSTACLE_CODE = 7


@dataclass(frozen=True)
class SurfaceClass:
    """One row of the paper's Table 1: rolling resistance range and slope penalty."""

    name: str
    code: int
    fr_min: float
    fr_max: float
    k0: float


#: The six surface classes of Table 1 (codes 0-5).
PAPER_SURFACES: tuple[SurfaceClass, ...] = (
    SurfaceClass("smooth_gravel", 0, 0.005, 0.015, 5.0),
    SurfaceClass("compacted_gravel", 1, 0.02, 0.03, 12.0),
    SurfaceClass("washboard_gravel", 2, 0.03, 0.04, 23.0),
    SurfaceClass("firm_dirt", 3, 0.04, 0.05, 29.0),
    SurfaceClass("dirt", 4, 0.05, 0.15, 40.0),
    SurfaceClass("sand", 5, 0.15, 0.35, 110.0),
)


@dataclass(frozen=True)
class CostParams:
    """Parameters of the terrain cost model (paper Sec. 2; D2-D6).

    `water_level_m` is off (`None`) by default: a real DEM's sea level is not the
    paper's 0.2 m; the paper scenarios set it to 0.2. `slope_method` is `"paper"`
    (Eq. 2-5) or `"horn"` (GDAL's); `undulation_method` is `"sigma"` (the paper's
    3x3 standard deviation) or `"roughness"` (residual of a fitted plane, zero on
    any uniform slope: choose it for 30-90 m DEMs, see docs/terrain.md).
    """

    c: float = 100.0
    k: float = 1.0
    epsilon: float = 0.001
    rho_obs_m: float = 20.0
    rho_und_m: float = 8.0
    undulation_threshold_m: float = 0.5
    max_gradeability_percent: float = 40.0
    water_level_m: float | None = None
    surfaces: tuple[SurfaceClass, ...] = field(default=PAPER_SURFACES)
    default_surface: int = 3
    slope_method: str = "paper"
    undulation_method: str = "sigma"

    def __post_init__(self) -> None:
        object.__setattr__(self, "surfaces", tuple(self.surfaces))
        _core.validate_cost_params(self)

    def surface_names(self) -> dict[int, str]:
        """Surface code → name, including water and obstacle."""
        names = {s.code: s.name for s in self.surfaces}
        names[WATER_CODE] = "water"
        names[OBSTACLE_CODE] = "obstacle"
        return names


@dataclass(frozen=True)
class Vehicle:
    """The vehicle: track width, wheelbase, steering limit and curvature limit.

    The safety distance of the heuristic (D8) is half the width; the smoothed
    path's curvature must stay below `max_curvature_per_m` (1/R_min); the front-
    wheel steering angle for curvature κ is `atan(wheelbase_m · κ)`. A feasible
    path keeps `required_clearance_m = width_m / 2 + safety_distance_m` metres
    from the edges of every impassable cell (the smoother's re-check; planners
    keep it with `PlanOptions(inflate_by_vehicle=True)`).

    Heading-dependent slope limits (all off by default, the paper's isotropic
    model): on every cell a move or a path segment crosses, the DEM gradient's
    component along the heading is the pitch (positive uphill) and its
    component across is the roll, both in percent. A move is refused when the
    pitch exceeds `max_pitch_up_percent`, its opposite exceeds
    `max_pitch_down_percent`, or the roll exceeds `max_roll_percent`; every
    planner honours them (`offroad.plan(..., vehicle=Vehicle(max_roll_percent=20))`),
    the smoothed path and `evaluate` report them. `roll_penalty` adds
    `roll_penalty·(roll%/100)²` per metre on each crossed cell (0 = off).
    """

    width_m: float = 2.0
    wheelbase_m: float = 2.8
    max_steering_deg: float = 35.0
    max_curvature_per_m: float = 0.15
    safety_distance_m: float = 0.0
    max_pitch_up_percent: float | None = None
    max_pitch_down_percent: float | None = None
    max_roll_percent: float | None = None
    roll_penalty: float = 0.0

    def __post_init__(self) -> None:
        _core.validate_vehicle(self)

    @property
    def required_clearance_m(self) -> float:
        """Least distance (m) from a feasible path to any impassable cell's square.

        >>> Vehicle(width_m=3.0, safety_distance_m=0.25).required_clearance_m
        1.75
        """
        return self.width_m / 2.0 + self.safety_distance_m

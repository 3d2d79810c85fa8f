"""offroad: global path planning for off-road vehicles over a DEM.

DEM → terrain layers (slope, surface, undulation, potential field) → grid search
(TA-BVNS-A* and the paper's baselines, plus an exact optimal planner) → node
filtering and curvature-bounded smoothing → honest metrics.

>>> import offroad
>>> sc = offroad.scenarios.paper(50)
>>> sc.terrain.shape
(50, 50)
"""

from offroad import scenarios
from offroad._core import __version__
from offroad.config import CostParams, SurfaceClass, Vehicle
from offroad.dem import Dem
from offroad.errors import (
    GoalBlockedError,
    GoalOutsideMapError,
    InternalError,
    InvalidInputError,
    InvalidParameterError,
    NoPathError,
    OffroadError,
    PlannerTimeoutError,
    PlanningError,
    StartBlockedError,
    StartOutsideMapError,
    TooLargeError,
    UnknownNameError,
)
from offroad.fit import CellSizeWarning, FitWarning, GeographicScaleWarning
from offroad.io import load_dem, rasterize_obstacles, write_geotiff
from offroad.landcover import landcover_layers
from offroad.metrics import PathMetrics, evaluate, evaluate_cells, evaluate_xy
from offroad.planning import (
    DEFAULT_PLANNER,
    PLANNERS,
    PlanOptions,
    PlanResult,
    plan,
    plan_on_costmap,
)
from offroad.route import Route, WaypointBlockedError, WaypointOutsideMapError, plan_route
from offroad.router import Router
from offroad.smoothing import (
    DEFAULT_SMOOTHER,
    SMOOTHERS,
    FilterParams,
    SmoothedPath,
    SmoothParams,
    Violation,
    smooth,
)
from offroad.surface import CostSurface, corridor, cost_surface, cost_surface_on_costmap
from offroad.terrain import LAYER_NAMES, Terrain

__all__ = [
    "DEFAULT_PLANNER",
    "DEFAULT_SMOOTHER",
    "LAYER_NAMES",
    "PLANNERS",
    "SMOOTHERS",
    "CellSizeWarning",
    "CostParams",
    "CostSurface",
    "Dem",
    "FilterParams",
    "FitWarning",
    "GeographicScaleWarning",
    "GoalBlockedError",
    "GoalOutsideMapError",
    "InternalError",
    "InvalidInputError",
    "InvalidParameterError",
    "NoPathError",
    "OffroadError",
    "PathMetrics",
    "PlanOptions",
    "PlanResult",
    "PlannerTimeoutError",
    "PlanningError",
    "Route",
    "Router",
    "SmoothParams",
    "SmoothedPath",
    "StartBlockedError",
    "StartOutsideMapError",
    "SurfaceClass",
    "Terrain",
    "TooLargeError",
    "UnknownNameError",
    "Vehicle",
    "Violation",
    "WaypointBlockedError",
    "WaypointOutsideMapError",
    "__version__",
    "corridor",
    "cost_surface",
    "cost_surface_on_costmap",
    "evaluate",
    "evaluate_cells",
    "evaluate_xy",
    "landcover_layers",
    "load_dem",
    "plan",
    "plan_on_costmap",
    "plan_route",
    "rasterize_obstacles",
    "scenarios",
    "smooth",
    "write_geotiff",
]

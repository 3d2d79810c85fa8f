# Type stubs of the native module offroad._core (crates/offroad-py).
# The dicts the functions return are TypedDicts named after what they hold;
# `tests/test_stubs.py` runs mypy.stubtest against the built module (the
# TypedDicts and private aliases exist for the type checker only).
from typing import Any, Literal, TypedDict, final, type_check_only

import numpy as np
import numpy.typing as npt

_SmootherName = Literal["bezier", "g2"]
_ViolationKind = Literal[
    "curvature", "clearance", "cost", "collision", "pitch_up", "pitch_down", "roll"
]

@type_check_only
class TerrainLayers(TypedDict):
    slope_percent: npt.NDArray[np.float64]
    theta: npt.NDArray[np.float64]
    impassable: npt.NDArray[np.bool_]
    surface: npt.NDArray[np.uint8]
    rolling_resistance: npt.NDArray[np.float64]
    surface_cost: npt.NDArray[np.float64]
    slope_penalty: npt.NDArray[np.float64]
    sigma: npt.NDArray[np.float64]
    roughness: npt.NDArray[np.float64]
    undulating: npt.NDArray[np.bool_]
    potential: npt.NDArray[np.float64]

@type_check_only
class RawPlan(TypedDict):
    cells: npt.NDArray[np.int64]
    search_nodes: int
    forward_nodes: int
    backward_nodes: int
    pushes: int
    reopenings: int
    cost_j: float
    terrain_cost: float
    risk: float
    search_cost: float
    meeting_cell: tuple[int, int] | None
    search_time_ms: float
    lower_bound: float | None
    gap_bound: float | None
    closed_by: npt.NDArray[np.uint8] | None

@type_check_only
class RawSmoothed(TypedDict):
    key_cells: npt.NDArray[np.int64]
    x: npt.NDArray[np.float64]
    y: npt.NDArray[np.float64]
    z: npt.NDArray[np.float64]
    heading: npt.NDArray[np.float64]
    curvature: npt.NDArray[np.float64]
    s: npt.NDArray[np.float64]
    feasible: bool
    violations: list[tuple[int, _ViolationKind, float, float]]
    filter_time_ms: float
    smooth_time_ms: float
    sample_spacing_m: float

@type_check_only
class RawMetrics(TypedDict):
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
    profile_s: npt.NDArray[np.float64]
    profile_kappa: npt.NDArray[np.float64]

@type_check_only
class RawAsc(TypedDict):
    cell_size: tuple[float, float]
    lower_left: tuple[float, float]
    origin: tuple[float, float]
    nodata: float | None
    values: npt.NDArray[np.float64]

__version__: str
STEPS_24: list[tuple[int, int]]
__all__ = [
    "STEPS_24",
    "GoalBlockedError",
    "GoalOutsideMapError",
    "InternalError",
    "InvalidInputError",
    "InvalidParameterError",
    "NoPathError",
    "OffroadError",
    "PlannerTimeoutError",
    "PlanningError",
    "Router",
    "StartBlockedError",
    "StartOutsideMapError",
    "TooLargeError",
    "UnknownNameError",
    "__version__",
    "build_terrain",
    "core_defaults_debug",
    "cost_surface",
    "cost_surface_on_costmap",
    "evaluate_cells",
    "evaluate_points",
    "flood_window",
    "inflated_mask",
    "parse_asc",
    "plan",
    "plan_on_costmap",
    "smooth_path",
    "terrain_bytes_estimate",
    "validate_cost_params",
    "validate_filter_params",
    "validate_plan_options",
    "validate_smooth_params",
    "validate_vehicle",
]

class OffroadError(Exception): ...
class InvalidInputError(OffroadError): ...
class InvalidParameterError(OffroadError): ...
class UnknownNameError(OffroadError): ...
class TooLargeError(OffroadError): ...
class InternalError(OffroadError): ...
class PlanningError(OffroadError): ...
class StartOutsideMapError(PlanningError): ...
class GoalOutsideMapError(PlanningError): ...
class StartBlockedError(PlanningError): ...
class GoalBlockedError(PlanningError): ...
class NoPathError(PlanningError): ...
class PlannerTimeoutError(PlanningError): ...

# Config objects are read by field name (`offroad.config`, `offroad.planning`,
# `offroad.smoothing` dataclasses, or any object with the same attributes).
def validate_cost_params(obj: Any) -> None: ...
def validate_vehicle(obj: Any) -> None: ...
def validate_plan_options(obj: Any) -> None: ...
def validate_filter_params(obj: Any) -> None: ...
def validate_smooth_params(obj: Any) -> None: ...
def core_defaults_debug() -> list[tuple[str, str]]: ...
def build_terrain(
    elevation: npt.NDArray[np.float64],
    cell_size_m: tuple[float, float],
    params: Any,
    seed: int,
    surface: npt.NDArray[np.uint8] | None = None,
    rolling_resistance: npt.NDArray[np.float64] | None = None,
    obstacles: npt.NDArray[np.bool_] | None = None,
) -> TerrainLayers: ...
def terrain_bytes_estimate(rows: int, cols: int) -> int: ...
def plan(
    terrain: Any,
    start: tuple[int, int],
    goal: tuple[int, int],
    options: Any,
    vehicle: Any = ...,
) -> RawPlan: ...
def inflated_mask(terrain: Any, vehicle: Any) -> npt.NDArray[np.bool_]: ...
def plan_on_costmap(
    cost: npt.NDArray[np.float64],
    start: tuple[int, int],
    goal: tuple[int, int],
    corner_cutting: bool,
    options: Any,
    cell_size_m: tuple[float, float] = ...,
) -> RawPlan: ...
def cost_surface(
    terrain: Any,
    sources: list[tuple[int, int]],
    targets: list[tuple[int, int]],
    max_cost: float | None,
    backward: bool,
    allocation: bool,
    options: Any,
    vehicle: Any = ...,
    source_costs: list[float] | None = ...,
) -> dict[str, Any]: ...
def cost_surface_on_costmap(
    cost: npt.NDArray[np.float64],
    sources: list[tuple[int, int]],
    targets: list[tuple[int, int]],
    max_cost: float | None,
    backward: bool,
    allocation: bool,
    corner_cutting: bool,
    cell_size_m: tuple[float, float] = ...,
) -> dict[str, Any]: ...
def flood_window(
    terrain: Any,
    labels: npt.NDArray[np.float64],
    roots: npt.NDArray[np.bool_],
    max_cost: float | None,
    options: Any,
    vehicle: Any = ...,
) -> dict[str, Any]: ...
def smooth_path(
    terrain: Any,
    cells: npt.NDArray[np.int64],
    vehicle: Any,
    smoother: _SmootherName,
    filter_params: Any,
    smooth_params: Any,
) -> RawSmoothed: ...
def evaluate_cells(
    terrain: Any,
    cells: npt.NDArray[np.int64],
    vehicle: Any,
    risk_weight: float,
) -> RawMetrics: ...
def evaluate_points(
    terrain: Any,
    points: npt.NDArray[np.float64],
    vehicle: Any,
    risk_weight: float,
) -> RawMetrics: ...
def parse_asc(data: bytes) -> RawAsc: ...
def _panic_for_tests() -> None: ...

@final
class Router:
    def __new__(
        cls, terrain: Any, options: Any, vehicle: Any = None, landmarks: int = 8
    ) -> Router: ...
    def add_landmark(self, threads: int = 2) -> tuple[int, int] | None: ...
    @property
    def landmarks(self) -> list[tuple[int, int]]: ...
    def distances(self, i: int) -> tuple[npt.NDArray[np.float32], npt.NDArray[np.float32]]: ...
    @property
    def bytes_per_cell(self) -> int: ...
    def plan(self, start: tuple[int, int], goal: tuple[int, int], options: Any) -> RawPlan: ...
    def plan_many(
        self,
        pairs: list[tuple[tuple[int, int], tuple[int, int]]],
        options: Any,
        threads: int | None = None,
    ) -> list[RawPlan]: ...
    def block(self, mask: npt.NDArray[np.bool_]) -> None: ...
    def save(self, path: str) -> None: ...
    @staticmethod
    def load(path: str, terrain: Any, options: Any, vehicle: Any = None) -> Router: ...

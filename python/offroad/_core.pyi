# Type stubs of the native module offroad._core (crates/offroad-py).
from typing import Any

import numpy as np
import numpy.typing as npt

__version__: str
__all__ = [
    "GoalBlockedError",
    "GoalOutsideMapError",
    "InternalError",
    "InvalidInputError",
    "InvalidParameterError",
    "NoPathError",
    "OffroadError",
    "PlannerTimeoutError",
    "PlanningError",
    "StartBlockedError",
    "StartOutsideMapError",
    "TooLargeError",
    "UnknownNameError",
    "__version__",
    "_panic_for_tests",
    "build_terrain",
    "core_defaults_debug",
    "evaluate_cells",
    "evaluate_points",
    "parse_asc",
    "plan",
    "plan_on_costmap",
    "smooth_path",
    "terrain_bytes_estimate",
    "validate_cost_params",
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

def validate_cost_params(obj: Any) -> None: ...
def validate_vehicle(obj: Any) -> None: ...
def core_defaults_debug() -> list[tuple[str, str]]: ...
def build_terrain(
    elevation: npt.NDArray[np.float64],
    dx: float,
    dy: float,
    params: Any,
    seed: int,
    surface: npt.NDArray[np.uint8] | None = None,
    rolling_resistance: npt.NDArray[np.float64] | None = None,
    obstacles: npt.NDArray[np.bool_] | None = None,
) -> dict[str, npt.NDArray[Any]]: ...
def terrain_bytes_estimate(rows: int, cols: int) -> int: ...
def plan(
    terrain: Any,
    start: tuple[int, int],
    goal: tuple[int, int],
    options: Any,
) -> dict[str, Any]: ...
def plan_on_costmap(
    cost: npt.NDArray[np.float64],
    start: tuple[int, int],
    goal: tuple[int, int],
    corner_cutting: bool,
    options: Any,
) -> dict[str, Any]: ...
def smooth_path(
    terrain: Any,
    cells: npt.NDArray[np.int64],
    vehicle: Any,
    smoother: str,
    filter_params: Any,
    smooth_params: Any,
) -> dict[str, Any]: ...
def evaluate_cells(
    terrain: Any,
    cells: npt.NDArray[np.int64],
    vehicle: Any,
    risk_weight: float,
) -> dict[str, Any]: ...
def evaluate_points(
    terrain: Any,
    points: npt.NDArray[np.float64],
    vehicle: Any,
    risk_weight: float,
) -> dict[str, Any]: ...
def parse_asc(data: bytes) -> dict[str, Any]: ...
def _panic_for_tests() -> None: ...

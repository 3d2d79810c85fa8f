"""The exception hierarchy of offroad: every error it raises is an `OffroadError`.

The classes are defined by the native module (so the Rust core raises these very
objects) and re-exported here; the two waypoint errors of `offroad.plan_route` are
defined here, under the same `PlanningError`::

    OffroadError
    ├── InvalidInputError       bad arrays, files, shapes, values
    ├── InvalidParameterError   a configuration value out of range
    ├── UnknownNameError        unknown planner / smoother / method name
    ├── TooLargeError           input too large (refused before allocating)
    ├── InternalError           a bug in offroad (please report it)
    └── PlanningError           no path could be returned
        ├── StartOutsideMapError, GoalOutsideMapError, WaypointOutsideMapError
        ├── StartBlockedError, GoalBlockedError, WaypointBlockedError
        ├── NoPathError         the search exhausted every reachable cell
        └── PlannerTimeoutError max_expansions or max_time_ms was hit first
"""

from offroad._core import (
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


class WaypointOutsideMapError(PlanningError):
    """An intermediate waypoint (a via point) lies outside the map."""


class WaypointBlockedError(PlanningError):
    """An intermediate waypoint (a via point) is on an impassable cell."""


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
    "WaypointBlockedError",
    "WaypointOutsideMapError",
]

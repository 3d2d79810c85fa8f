"""The exception hierarchy of offroad: every error it raises is an `OffroadError`.

The classes are defined by the native module (so the Rust core raises these very
objects) and re-exported here::

    OffroadError
    ├── InvalidInputError       bad arrays, files, shapes, values
    ├── InvalidParameterError   a configuration value out of range
    ├── UnknownNameError        unknown planner / smoother / method name
    ├── TooLargeError           input too large (refused before allocating)
    ├── InternalError           a bug in offroad (please report it)
    └── PlanningError           no path could be returned
        ├── StartOutsideMapError, GoalOutsideMapError
        ├── StartBlockedError, GoalBlockedError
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
]

"""Routes through waypoints: :func:`plan_route` plans one leg per pair of
consecutive waypoints with :func:`offroad.plan` and joins them into a
:class:`Route`.

A :class:`Route` is a :class:`~offroad.PlanResult` of the whole route (its cells
joined, the shared waypoint cells once; ``length_m``, ``cost_j``,
``terrain_cost``, ``risk``, ``search_cost``, ``lower_bound`` and the search counts
summed over the legs), so every function that takes a plan result (``evaluate``, the plots, the
writers of :mod:`offroad.routes`) takes a route. ``legs`` keeps each leg's
result and ``leg_metrics`` its :class:`~offroad.PathMetrics`.

With ``smooth=True`` each leg is smoothed on its own, so the route passes exactly
through every waypoint; the joined :class:`~offroad.SmoothedPath` is feasible
only when every leg is and the vehicle can keep its heading through each
waypoint: a heading change at a waypoint is a corner (a stop and turn on the
spot), reported as a ``curvature`` violation of unbounded value at that sample.

Every waypoint is checked before any search: one outside the map raises
:class:`~offroad.StartOutsideMapError`, :class:`~offroad.GoalOutsideMapError` or
:class:`WaypointOutsideMapError`, one on an impassable cell
:class:`~offroad.StartBlockedError`, :class:`~offroad.GoalBlockedError` or
:class:`WaypointBlockedError`, with the reason read from the terrain layers
(:func:`why_impassable`, defined in :mod:`offroad.planning`: nodata, water, an
obstacle, too steep, or within the vehicle's footprint of one of these).

>>> import offroad
>>> sc = offroad.scenarios.paper(50)
>>> r = offroad.plan_route(sc.terrain, [sc.start, (10, 30), sc.goal], planner="optimal")
>>> len(r.legs), tuple(r.cells[0]) == sc.start, tuple(r.cells[-1]) == sc.goal
(2, True, True)
>>> abs(r.cost_j - sum(leg.cost_j for leg in r.legs)) < 1e-9
True
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from offroad.config import Vehicle
from offroad.errors import (
    GoalBlockedError,
    GoalOutsideMapError,
    InvalidInputError,
    PlanningError,
    StartBlockedError,
    StartOutsideMapError,
    WaypointBlockedError,
    WaypointOutsideMapError,
)
from offroad.metrics import PathMetrics, evaluate
from offroad.planning import (
    PlannerName,
    PlanOptions,
    PlanResult,
    attach_smoothed,
    inflated_mask,
    options_from,
    plan,
    smooth_params_for,
    why_impassable,
)
from offroad.smoothing import DEFAULT_SMOOTHER, SmoothedPath, SmootherName, Violation

if TYPE_CHECKING:
    from offroad.router import Router
    from offroad.terrain import Terrain

__all__ = [
    "HEADING_TOLERANCE_RAD",
    "Route",
    "WaypointBlockedError",
    "WaypointOutsideMapError",
    "check_waypoints",
    "join_smoothed",
    "plan_route",
    "waypoint_name",
    "why_impassable",
]

#: Largest heading change (radians) at a waypoint that the joined smoothed route
#: treats as continuous.
HEADING_TOLERANCE_RAD = 1e-6


@dataclass
class Route(PlanResult):
    """One route through waypoints: the joined :class:`~offroad.PlanResult` of its
    legs (see the module docstring), with ``waypoints`` (k×2 cells), ``legs``
    (each leg's result, smoothed when the route is) and ``leg_metrics`` (each
    leg's metrics: of its smoothed path when smoothed, else of its grid path)."""

    waypoints: np.ndarray = field(default_factory=lambda: np.zeros((0, 2), dtype=np.int64))
    legs: list[PlanResult] = field(default_factory=list)
    leg_metrics: list[PathMetrics] = field(default_factory=list)

    def __repr__(self) -> str:
        return (
            f"Route({self.planner}: {len(self.legs)} legs, {len(self.cells)} cells, "
            f"{self.length_m:.2f} m, J={self.cost_j:.2f}, {self.search_nodes} search nodes)"
        )


def waypoint_name(index: int, count: int) -> str:
    """``start``, ``goal`` or ``via point i`` (1-based) for waypoint ``index`` of ``count``.

    >>> [waypoint_name(i, 4) for i in range(4)]
    ['start', 'via point 1', 'via point 2', 'goal']
    """
    if index == 0:
        return "start"
    if index == count - 1:
        return "goal"
    return f"via point {index}"


def check_waypoints(
    terrain: Terrain,
    points: Sequence[Sequence[int]] | np.ndarray,
    vehicle: Vehicle | None = None,
    inflate: bool = False,
    names: Sequence[str] | None = None,
) -> None:
    """Raises the typed error of the first waypoint ((row, col) cells, start first,
    goal last) outside the map or on an impassable cell, saying why
    (:func:`why_impassable`; with ``inflate``, also one within the vehicle's footprint
    of an impassable cell). ``names`` replaces the ``start (r, c)`` / ``via point i
    (r, c)`` / ``goal (r, c)`` that the messages begin with (the command line names
    the point as it was given)."""
    a = _as_waypoints(points)
    vehicle = Vehicle() if vehicle is None else vehicle
    rows, cols = terrain.shape
    k = len(a)
    label = list(names) if names is not None else []
    if len(label) != k:
        label = [f"{waypoint_name(i, k)} ({r}, {c})" for i, (r, c) in enumerate(a)]
    for i, (r, c) in enumerate(a):
        if not (0 <= r < rows and 0 <= c < cols):
            cls = {0: StartOutsideMapError, k - 1: GoalOutsideMapError}.get(
                i, WaypointOutsideMapError
            )
            raise cls(f"{label[i]} is outside the map: rows 0..{rows - 1}, cols 0..{cols - 1}")
    # The inflated mask is built once for all waypoints (inflate_by_vehicle only).
    inflated = inflated_mask(terrain, vehicle) if inflate else None
    for i, (r, c) in enumerate(a):
        near = inflated is not None and bool(inflated[r, c])
        why = why_impassable(terrain, (int(r), int(c)), vehicle, near)
        if why is not None:
            cls = {0: StartBlockedError, k - 1: GoalBlockedError}.get(i, WaypointBlockedError)
            on = bool(terrain.impassable[r, c])
            raise cls(f"{label[i]} is {'on an impassable cell: ' if on else ''}{why}")


def _as_waypoints(waypoints: Sequence[Sequence[int]] | np.ndarray) -> np.ndarray:
    try:
        a = np.asarray(waypoints)
    except (TypeError, ValueError):
        a = np.zeros((0,))
    if a.ndim != 2 or a.shape[1] != 2 or len(a) < 2:
        raise InvalidInputError(
            "waypoints must be a sequence of at least two (row, col) cells, "
            f"got {np.shape(waypoints) if a.ndim else waypoints!r}"
        )
    if not np.issubdtype(a.dtype, np.integer):
        if not np.issubdtype(a.dtype, np.number) or np.any(a != np.round(a)):
            raise InvalidInputError("waypoints must be integer (row, col) cells")
    return a.astype(np.int64)


def join_smoothed(legs: Sequence[SmoothedPath], max_curvature_per_m: float) -> SmoothedPath:
    """The smoothed legs as one path: samples concatenated (each waypoint once, arc
    length continued), key cells joined, violations re-indexed; a heading change
    of more than :data:`HEADING_TOLERANCE_RAD` at a waypoint sets the curvature
    there to ±inf and adds a ``curvature`` violation (value inf, limit
    ``max_curvature_per_m``)."""
    first = legs[0]
    xy, z, heading, kappa, s, keys = (
        [first.xy],
        [first.z],
        [first.heading],
        [np.array(first.curvature, dtype=np.float64)],
        [first.s],
        [first.key_cells],
    )
    violations = list(first.violations)
    offset, s_end = len(first.s) - 1, first.length_m
    for leg in legs[1:]:
        turn = float(np.angle(np.exp(1j * (leg.heading[0] - heading[-1][-1]))))
        if abs(turn) > HEADING_TOLERANCE_RAD:
            kappa[-1][-1] = np.copysign(np.inf, turn)
            violations.append(Violation(offset, "curvature", np.inf, max_curvature_per_m))
        violations += [
            Violation(v.sample + offset, v.kind, v.value, v.limit)
            for v in leg.violations
            if v.sample > 0
        ]
        xy.append(leg.xy[1:])
        z.append(leg.z[1:])
        heading.append(leg.heading[1:])
        kappa.append(np.array(leg.curvature[1:], dtype=np.float64))
        s.append(np.asarray(leg.s[1:]) + s_end)
        keys.append(leg.key_cells[1:])
        offset += len(leg.s) - 1
        s_end += leg.length_m
    return SmoothedPath(
        smoother=first.smoother,
        xy=np.concatenate(xy),
        z=np.concatenate(z),
        heading=np.concatenate(heading),
        curvature=np.concatenate(kappa),
        s=np.concatenate(s),
        key_cells=np.concatenate(keys),
        feasible=not violations,
        violations=violations,
        filter_time_ms=sum(leg.filter_time_ms for leg in legs),
        smooth_time_ms=sum(leg.smooth_time_ms for leg in legs),
        sample_spacing_m=first.sample_spacing_m,
    )


def _or_closed(legs: Sequence[PlanResult]) -> np.ndarray | None:
    masks = [leg.closed_by for leg in legs]
    if any(m is None for m in masks):
        return None
    out = np.zeros_like(masks[0])
    for m in masks:
        out |= m
    return out


def plan_route(
    terrain: Terrain,
    waypoints: Sequence[Sequence[int]] | np.ndarray,
    planner: PlannerName | None = None,
    *,
    options: PlanOptions | None = None,
    vehicle: Vehicle | None = None,
    smooth: bool = False,
    smoother: SmootherName = DEFAULT_SMOOTHER,
    sample_spacing_m: float | None = None,
    router: Router | None = None,
    **overrides: Any,
) -> Route:
    """Plans one route through ``waypoints`` ((row, col) cells, start first, goal
    last, at least two) in order, one :func:`offroad.plan` call per leg with the
    same ``planner``, ``options``, ``vehicle``, ``smooth``, ``smoother``,
    ``sample_spacing_m`` (None = automatic, a quarter of the smaller cell side) and
    ``overrides``; returns the joined :class:`Route` (module docstring). With a
    ``router`` (an :class:`offroad.Router` of this terrain and vehicle) each leg is
    its exact ``optimal`` query instead.

    Raises:
        InvalidInputError: fewer than two waypoints, or not integer cells.
        StartOutsideMapError, GoalOutsideMapError, WaypointOutsideMapError: a
            waypoint outside the map (checked before any search).
        StartBlockedError, GoalBlockedError, WaypointBlockedError: a waypoint on
            an impassable cell; the message says why.
        PlanningError: a leg has no path or hits a search limit (the message
            names the leg).
    """
    points = _as_waypoints(waypoints)
    vehicle = Vehicle() if vehicle is None else vehicle
    opts = options_from(planner, vehicle, dict(overrides), base=options)
    params = smooth_params_for(sample_spacing_m) if smooth else None
    check_waypoints(terrain, points, vehicle, opts.inflate_by_vehicle)
    legs: list[PlanResult] = []
    k = len(points)
    for i in range(k - 1):
        a, b = (
            (int(points[i][0]), int(points[i][1])),
            (int(points[i + 1][0]), int(points[i + 1][1])),
        )
        try:
            if router is None:
                leg = plan(
                    terrain,
                    a,
                    b,
                    options=opts,
                    vehicle=vehicle,
                    smooth=smooth,
                    smoother=smoother,
                    sample_spacing_m=sample_spacing_m,
                )
            else:
                leg = router.plan(a, b, options=opts)
                if params is not None:
                    attach_smoothed(terrain, leg, vehicle, smoother, params)
        except PlanningError as e:
            if k == 2:
                raise
            raise type(e)(
                f"leg {i + 1} ({waypoint_name(i, k)} {a} → {waypoint_name(i + 1, k)} {b}): {e}"
            ) from None
        legs.append(leg)
    metrics = [
        evaluate(
            terrain,
            leg.smoothed if leg.smoothed is not None else leg,
            vehicle=vehicle,
            risk_weight=opts.risk_weight,
        )
        for leg in legs
    ]
    cells = np.concatenate([legs[0].cells, *(leg.cells[1:] for leg in legs[1:])])
    xy = np.concatenate([legs[0].xy, *(leg.xy[1:] for leg in legs[1:])])
    times: dict[str, float] = {}
    for leg in legs:
        for key, ms in leg.times_ms.items():
            times[key] = times.get(key, 0.0) + float(ms)
    if "layers" in times:
        times["layers"] = terrain.build_time_ms
    smoothed = None
    if smooth:
        parts = [leg.smoothed for leg in legs]
        assert all(p is not None for p in parts)
        smoothed = join_smoothed([p for p in parts if p is not None], vehicle.max_curvature_per_m)
    # The optimum through the waypoints in order is the sum of the legs' optima,
    # so the sum of the legs' proven lower bounds bounds it.
    bounds = [leg.lower_bound for leg in legs]
    lower = None if any(b is None for b in bounds) else sum(b for b in bounds if b is not None)
    cost_j = sum(leg.cost_j for leg in legs)
    return Route(
        planner=legs[0].planner,
        cells=cells,
        xy=xy,
        length_m=sum(leg.length_m for leg in legs),
        search_nodes=sum(leg.search_nodes for leg in legs),
        forward_nodes=sum(leg.forward_nodes for leg in legs),
        backward_nodes=sum(leg.backward_nodes for leg in legs),
        pushes=sum(leg.pushes for leg in legs),
        reopenings=sum(leg.reopenings for leg in legs),
        search_time_ms=sum(leg.search_time_ms for leg in legs),
        cost_j=cost_j,
        terrain_cost=sum(leg.terrain_cost for leg in legs),
        risk=sum(leg.risk for leg in legs),
        search_cost=sum(leg.search_cost for leg in legs),
        meeting_cell=legs[0].meeting_cell if len(legs) == 1 else None,
        closed_by=_or_closed(legs),
        lower_bound=lower,
        gap_bound=cost_j / lower - 1 if lower else None,
        options=legs[0].options,
        key_cells=None if smoothed is None else smoothed.key_cells,
        smoothed=smoothed,
        times_ms=times,
        waypoints=points,
        legs=legs,
        leg_metrics=metrics,
    )

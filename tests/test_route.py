"""offroad.plan_route: one route through waypoints, joined from legs planned one by one."""

from __future__ import annotations

import itertools

import numpy as np
import offroad
import pytest
from offroad import Dem, Terrain, plan, plan_route
from offroad.route import HEADING_TOLERANCE_RAD, why_impassable


@pytest.fixture(scope="module")
def small() -> Terrain:
    """A 12 x 16 hilly map of 2 m cells with a wall of obstacles between the waypoints."""
    rng = np.random.default_rng(5)
    z = np.cumsum(rng.normal(0.0, 0.05, (12, 16)), axis=1)
    obstacles = np.zeros((12, 16), dtype=bool)
    obstacles[2:10, 7] = True
    return Terrain(Dem(z, cell_size_m=2.0), obstacles=obstacles)


def test_route_equals_the_sum_of_its_legs_planned_separately(small: Terrain) -> None:
    pts = [(1, 1), (10, 6), (1, 14), (6, 10)]
    route = plan_route(small, pts, planner="optimal")
    legs = [plan(small, a, b, "optimal") for a, b in itertools.pairwise(pts)]
    assert len(route.legs) == 3
    for got, want in zip(route.legs, legs, strict=True):
        np.testing.assert_array_equal(got.cells, want.cells)
        assert got.cost_j == want.cost_j
    # The cells are joined with each shared waypoint once.
    joined = np.concatenate([legs[0].cells, legs[1].cells[1:], legs[2].cells[1:]])
    np.testing.assert_array_equal(route.cells, joined)
    np.testing.assert_array_equal(route.xy, small.dem.cell_to_xy(joined))
    for name in ("length_m", "cost_j", "terrain_cost", "risk", "search_nodes", "search_cost"):
        assert getattr(route, name) == pytest.approx(
            sum(getattr(leg, name) for leg in legs), rel=1e-12, abs=1e-12
        ), name
    np.testing.assert_array_equal(route.waypoints, pts)
    # The joined path evaluates to the same totals, move by move.
    m = offroad.evaluate(small, route)
    assert m.length_2d_m == pytest.approx(route.length_m, rel=1e-12)
    assert m.terrain_cost == pytest.approx(route.terrain_cost, rel=1e-9)
    # Per-leg metrics: each leg's own grid path.
    assert [lm.length_2d_m for lm in route.leg_metrics] == pytest.approx(
        [leg.length_m for leg in legs], rel=1e-12
    )
    # The searched cells are the union of the legs'.
    assert route.closed is not None
    union = np.logical_or.reduce([leg.closed for leg in legs])
    np.testing.assert_array_equal(route.closed, union)


def test_two_waypoints_is_plan(small: Terrain) -> None:
    r = plan(small, (1, 1), (10, 14), "ta-bvns")
    route = plan_route(small, [(1, 1), (10, 14)], planner="ta-bvns")
    np.testing.assert_array_equal(route.cells, r.cells)
    assert (route.cost_j, route.search_nodes, route.meeting_cell) == (
        r.cost_j,
        r.search_nodes,
        r.meeting_cell,
    )


def test_smoothed_route_passes_through_each_waypoint_and_flags_corners() -> None:
    # Uniform rolling resistance: the straight line is the cheapest route (with f_r sampled
    # per cell, smoothing keeps the cheaper cells the planner found and may bend).
    t = Terrain(
        Dem(np.zeros((30, 30)), cell_size_m=1.0), rolling_resistance=np.full((30, 30), 0.045)
    )
    v = offroad.Vehicle(width_m=1.0)
    # Straight through: the via point lies on the line, the heading does not change.
    straight = plan_route(t, [(15, 2), (15, 14), (15, 27)], "optimal", vehicle=v, smooth=True)
    sp = straight.smoothed
    assert sp is not None and sp.feasible and not sp.violations
    assert np.any(np.all(np.isclose(sp.xy, t.dem.cell_to_xy((15, 14)), atol=1e-9), axis=1))
    assert np.all(np.diff(sp.s) >= 0) and sp.s[-1] == pytest.approx(25.0, abs=1e-6)
    # A right angle at the via point: the legs meet there, the corner is a violation.
    bent = plan_route(t, [(15, 2), (15, 14), (2, 14)], "optimal", vehicle=v, smooth=True)
    sp = bent.smoothed
    assert sp is not None and not sp.feasible
    joint = len(bent.legs[0].smoothed.s) - 1  # type: ignore[union-attr]
    np.testing.assert_allclose(sp.xy[joint], t.dem.cell_to_xy((15, 14)), atol=1e-9)
    corner = [w for w in sp.violations if w.sample == joint]
    assert corner and corner[0].kind == "curvature" and corner[0].value == np.inf
    assert corner[0].limit == v.max_curvature_per_m and np.isinf(sp.curvature[joint])
    assert len(sp.s) == sum(len(leg.smoothed.s) for leg in bent.legs) - 1  # type: ignore[union-attr]
    assert HEADING_TOLERANCE_RAD < 1e-3


def test_waypoint_errors_are_typed_and_say_why() -> None:
    z = np.zeros((20, 20))
    z[0, 0] = np.nan
    z[10:14, 15:19] = np.arange(4)[:, None] * 2.0  # a 200 % step
    surface = np.full((20, 20), 4, dtype=np.uint8)
    surface[5, 5] = 6
    obstacles = np.zeros((20, 20), dtype=bool)
    obstacles[8, 8] = True
    t = Terrain(Dem(z), surface=surface, obstacles=obstacles)
    with pytest.raises(offroad.StartBlockedError, match=r"start \(0, 0\) .*nodata"):
        plan_route(t, [(0, 0), (19, 19)])
    with pytest.raises(offroad.WaypointBlockedError, match=r"via point 1 \(5, 5\) .*water"):
        plan_route(t, [(2, 2), (5, 5), (19, 19)])
    with pytest.raises(offroad.WaypointBlockedError, match=r"via point 2 \(8, 8\) .*obstacle"):
        plan_route(t, [(2, 2), (3, 3), (8, 8), (19, 19)])
    with pytest.raises(offroad.GoalBlockedError, match=r"goal \(11, 16\) .*too steep"):
        plan_route(t, [(2, 2), (11, 16)])
    with pytest.raises(offroad.WaypointOutsideMapError, match=r"via point 1 \(25, 3\) is outside"):
        plan_route(t, [(2, 2), (25, 3), (19, 19)])
    with pytest.raises(offroad.GoalOutsideMapError, match=r"rows 0\.\.19, cols 0\.\.19"):
        plan_route(t, [(2, 2), (3, 3), (-1, 19)])
    with pytest.raises(offroad.InvalidInputError, match="at least two"):
        plan_route(t, [(2, 2)])
    assert why_impassable(t, (2, 2)) is None
    # Typed errors are planning errors: the CLI's exit 1 path catches them.
    assert issubclass(offroad.WaypointBlockedError, offroad.PlanningError)


def test_a_leg_without_path_names_the_leg() -> None:
    obstacles = np.zeros((10, 10), dtype=bool)
    obstacles[:, 5] = True
    t = Terrain(Dem(np.zeros((10, 10))), obstacles=obstacles)
    with pytest.raises(
        offroad.NoPathError, match=r"leg 2 \(via point 1 \(2, 2\) → goal \(2, 8\)\)"
    ):
        plan_route(t, [(8, 1), (2, 2), (2, 8)], "optimal")

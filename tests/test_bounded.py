"""`planner="bounded"` and the proven lower bounds of every planner (issue #11 item 2),
against the independent reference Dijkstra of `tests/reference_costs.py`."""

from __future__ import annotations

import numpy as np
import offroad
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tests import reference_costs as ref
from tests.helpers import dijkstra_reference, random_terrain

TOL = 1e-9


def _endpoints(terrain, rng):
    free = np.argwhere(~terrain.impassable)
    a, b = rng.choice(len(free), size=2, replace=False)
    return tuple(map(int, free[a])), tuple(map(int, free[b]))


def _check_bounded(terrain, start, goal, eps, risk_weight=0.0):
    j_star = dijkstra_reference(terrain, start, goal, risk_weight=risk_weight)
    if not np.isfinite(j_star):
        with pytest.raises(offroad.NoPathError):
            offroad.plan(terrain, start, goal, planner="bounded", suboptimality=eps)
        return
    r = offroad.plan(
        terrain, start, goal, planner="bounded", suboptimality=eps, risk_weight=risk_weight
    )
    assert r.cost_j <= (1 + eps) * j_star * (1 + TOL)
    assert r.cost_j >= j_star * (1 - TOL)
    assert r.lower_bound is not None and r.lower_bound <= j_star * (1 + TOL)
    assert r.gap_bound == r.cost_j / r.lower_bound - 1
    assert r.gap_bound <= eps + 1e-12
    if eps == 0:
        assert r.cost_j == pytest.approx(j_star, rel=TOL)


@given(
    seed=st.integers(0, 2**32 - 1),
    eps=st.sampled_from([0.0, 0.01, 0.05, 0.2, 1.0]),
    square=st.booleans(),
)
@settings(max_examples=40, deadline=None)
def test_bounded_is_within_its_suboptimality_of_the_reference(seed, eps, square):
    rng = np.random.default_rng(seed)
    dx, dy = (1.0, 1.0) if square else (1.5, 0.75)
    t = random_terrain(rng, 8 + seed % 4, 10, dx=dx, dy=dy, obstacle_fraction=0.15)
    start, goal = _endpoints(t, rng)
    _check_bounded(t, start, goal, eps)


@pytest.mark.parametrize("seed", range(6))
def test_bounded_with_risk(seed):
    rng = np.random.default_rng(500 + seed)
    t = random_terrain(rng, 9, 9, obstacle_fraction=0.1)
    _check_bounded(t, *_endpoints(t, rng), eps=0.05, risk_weight=1e-3)


@pytest.mark.parametrize("seed", range(8))
def test_every_planner_reports_a_true_lower_bound(seed):
    rng = np.random.default_rng(700 + seed)
    t = random_terrain(rng, 9, 11, obstacle_fraction=0.1)
    start, goal = _endpoints(t, rng)
    j_star = dijkstra_reference(t, start, goal)
    if not np.isfinite(j_star):
        return
    for name in offroad.PLANNERS:
        r = offroad.plan(t, start, goal, planner=name)
        assert r.lower_bound is not None and 0 < r.lower_bound <= j_star * (1 + TOL), name
        assert r.gap_bound == r.cost_j / r.lower_bound - 1, name
        assert r.gap_bound >= 0, name
        if name == "optimal":
            assert (r.lower_bound, r.gap_bound) == (r.cost_j, 0.0)
    costmap = offroad.plan_on_costmap(np.ones((4, 5)), (0, 0), (3, 4))
    assert (costmap.lower_bound, costmap.gap_bound) == (costmap.cost_j, 0.0)


@pytest.mark.parametrize("seed", range(6))
def test_the_heuristic_is_admissible_at_every_cell(seed):
    """h(v) (the paper planners' lower_bound from v, over the 24 moves: the norm of the
    move set at the least rate plus the net climb at the least k0) never exceeds the
    reference's least cost from v to the goal, on every passable cell."""
    rng = np.random.default_rng(900 + seed)
    dx, dy = (1.0, 1.0) if seed % 2 == 0 else (0.8, 1.7)
    t = random_terrain(rng, 8, 9, dx=dx, dy=dy, obstacle_fraction=0.1, relief_m=1.5)
    _, goal = _endpoints(t, rng)
    checked = 0
    for v in map(tuple, np.argwhere(~t.impassable)):
        v = (int(v[0]), int(v[1]))
        if v == goal:
            continue
        d = float(ref.dijkstra(t, v, t.cell_size_m)[goal])
        h = offroad.plan(t, v, goal, planner="astar-2d").lower_bound if np.isfinite(d) else None
        if h is not None:
            assert h <= d * (1 + TOL), (v, h, d)
            checked += 1
    assert checked > 10


def test_suboptimality_is_an_option():
    assert offroad.PlanOptions().suboptimality == 0.05
    assert "bounded" in offroad.PLANNERS
    assert "bounded" not in offroad.planning.PAPER_PLANNERS
    with pytest.raises(offroad.InvalidParameterError, match="suboptimality"):
        offroad.PlanOptions(suboptimality=-0.01)


def test_a_route_through_waypoints_sums_the_legs_bounds():
    sc = offroad.scenarios.paper(50)
    free = np.argwhere(~sc.terrain.impassable)
    via = tuple(map(int, free[len(free) // 2]))
    points = [sc.start, via, sc.goal]
    r = offroad.plan_route(sc.terrain, points, planner="bounded")
    assert r.lower_bound == sum(leg.lower_bound for leg in r.legs)
    assert r.gap_bound == r.cost_j / r.lower_bound - 1 <= 0.05 + 1e-12
    best = offroad.plan_route(sc.terrain, points, planner="optimal")
    assert r.lower_bound <= best.cost_j * (1 + TOL) and best.gap_bound == 0

"""The planners (issue 3): exactness of `optimal`, path invariants, errors, limits, threads."""

from __future__ import annotations

import itertools
import os
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import offroad
import pytest

from tests.helpers import check_path, d4_cost, dijkstra_reference, random_terrain

LONG_MOVES = {"ta-bvns": True, "optimal": True, "bounded": True}


def _endpoints(terrain, rng):
    free = np.argwhere(~terrain.impassable)
    a, b = rng.choice(len(free), size=2, replace=False)
    return tuple(map(int, free[a])), tuple(map(int, free[b]))


@pytest.mark.parametrize("seed", range(12))
def test_optimal_equals_dijkstra_and_is_never_beaten(seed):
    rng = np.random.default_rng(seed)
    dx, dy = (1.0, 1.0) if seed % 2 == 0 else (1.5, 0.75)
    t = random_terrain(rng, 9 + seed % 4, 11, dx=dx, dy=dy, obstacle_fraction=0.15)
    start, goal = _endpoints(t, rng)
    ref = dijkstra_reference(t, start, goal)
    if not np.isfinite(ref):
        with pytest.raises(offroad.NoPathError):
            offroad.plan(t, start, goal, planner="optimal")
        return
    best = offroad.plan(t, start, goal, planner="optimal")
    assert best.cost_j == pytest.approx(ref, rel=1e-9)
    check_path(t, best, long_moves=True)
    for name in offroad.PLANNERS:
        r = offroad.plan(t, start, goal, planner=name)
        check_path(t, r, long_moves=LONG_MOVES.get(name, False))
        assert r.cost_j >= best.cost_j * (1 - 1e-12), name


@pytest.mark.parametrize("seed", range(4))
def test_optimal_8_connected_and_with_risk(seed):
    rng = np.random.default_rng(100 + seed)
    t = random_terrain(rng, 10, 10, obstacle_fraction=0.1)
    start, goal = _endpoints(t, rng)
    ref8 = dijkstra_reference(t, start, goal, neighbourhood=8)
    if np.isfinite(ref8):
        r8 = offroad.plan(t, start, goal, planner="optimal", optimal_neighbourhood=8)
        assert r8.cost_j == pytest.approx(ref8, rel=1e-9)
        check_path(t, r8, long_moves=False)
    ref_risk = dijkstra_reference(t, start, goal, risk_weight=1e-3)
    if np.isfinite(ref_risk):
        rr = offroad.plan(t, start, goal, planner="optimal", risk_weight=1e-3)
        assert rr.cost_j == pytest.approx(ref_risk, rel=1e-9)


def test_every_planner_on_the_paper_maps(paper_scenarios, capsys):
    rows = []
    for size, sc in paper_scenarios.items():
        results = {
            name: offroad.plan(sc.terrain, sc.start, sc.goal, planner=name)
            for name in offroad.PLANNERS
        }
        for name, r in results.items():
            check_path(sc.terrain, r, long_moves=LONG_MOVES.get(name, False))
            assert tuple(r.cells[0]) == sc.start and tuple(r.cells[-1]) == sc.goal
            assert r.cost_j >= results["optimal"].cost_j * (1 - 1e-12)
            assert r.search_nodes == r.forward_nodes + r.backward_nodes
            assert int(r.closed.sum()) <= r.search_nodes
            rows.append((size, name, r.search_nodes, r.length_m, r.cost_j))
        if size == 200:
            assert results["ta-bvns"].search_nodes < results["ta-astar"].search_nodes
        assert results["ta-bvns"].meeting_cell is not None
    with capsys.disabled():
        print("\nmap   planner     nodes   length_m        J")
        for size, name, nodes, length, j in rows:
            print(f"{size:<5} {name:<10} {nodes:>6} {length:>9.2f} {j:>9.2f}")


def test_mechanisms_can_be_switched_off(paper_scenarios):
    sc = paper_scenarios[100]
    base = offroad.plan(sc.terrain, sc.start, sc.goal, planner="ta-bvns")
    plain = offroad.plan(
        sc.terrain,
        sc.start,
        sc.goal,
        planner="ta-bvns",
        bidirectional=False,
        variable_neighbourhood=False,
        exponential_weighting=False,
    )
    ta = offroad.plan(sc.terrain, sc.start, sc.goal, planner="ta-astar")
    # All three mechanisms off is exactly TA-A*.
    assert plain.search_nodes == ta.search_nodes
    np.testing.assert_array_equal(plain.cells, ta.cells)
    assert plain.backward_nodes == 0 and plain.meeting_cell is None
    assert base.backward_nodes > 0
    no_vn = offroad.plan(
        sc.terrain, sc.start, sc.goal, planner="ta-bvns", variable_neighbourhood=False
    )
    steps = np.abs(np.diff(no_vn.cells, axis=0)).max()
    assert steps == 1


def test_terrain_cost_is_the_sum_of_d4(paper_scenarios):
    sc = paper_scenarios[50]
    r = offroad.plan(sc.terrain, sc.start, sc.goal, planner="ta-bvns")
    cells = [tuple(map(int, c)) for c in r.cells]
    total = sum(d4_cost(sc.terrain, a, b) for a, b in itertools.pairwise(cells))
    assert r.terrain_cost == pytest.approx(total, rel=1e-12)
    assert r.cost_j == pytest.approx(total, rel=1e-12)  # risk_weight = 0


def _walled():
    z = np.zeros((12, 12))
    obstacles = np.zeros((12, 12), dtype=bool)
    obstacles[4:9, 4] = obstacles[4:9, 8] = obstacles[4, 4:9] = obstacles[8, 4:9] = True
    return offroad.Terrain(offroad.Dem(z), obstacles=obstacles)


@pytest.mark.parametrize("planner", offroad.PLANNERS)
def test_planning_errors_are_typed(planner):
    t = _walled()
    with pytest.raises(offroad.StartOutsideMapError, match="outside"):
        offroad.plan(t, (-1, 0), (1, 1), planner=planner)
    with pytest.raises(offroad.GoalOutsideMapError):
        offroad.plan(t, (0, 0), (12, 0), planner=planner)
    with pytest.raises(offroad.StartBlockedError):
        offroad.plan(t, (4, 4), (0, 0), planner=planner)
    with pytest.raises(offroad.GoalBlockedError):
        offroad.plan(t, (0, 0), (8, 8), planner=planner)
    with pytest.raises(offroad.NoPathError):
        offroad.plan(t, (0, 0), (6, 6), planner=planner)
    with pytest.raises(offroad.NoPathError):
        offroad.plan(t, (6, 6), (0, 0), planner=planner)
    with pytest.raises(offroad.PlannerTimeoutError):
        offroad.plan(t, (0, 0), (11, 11), planner=planner, max_expansions=1)
    same = offroad.plan(t, (2, 3), (2, 3), planner=planner)
    assert same.cells.tolist() == [[2, 3]] and same.cost_j == 0.0
    assert issubclass(offroad.PlannerTimeoutError, offroad.PlanningError)
    assert issubclass(offroad.PlanningError, offroad.OffroadError)


def test_bad_options_are_rejected():
    t = _walled()
    with pytest.raises(offroad.UnknownNameError, match="dijkstra"):
        offroad.plan(t, (0, 0), (1, 1), planner="dijkstra")
    with pytest.raises(offroad.InvalidParameterError, match="unknown plan option"):
        offroad.plan(t, (0, 0), (1, 1), alfa=0.2)
    with pytest.raises(offroad.InvalidParameterError):
        offroad.plan(t, (0, 0), (1, 1), alpha=-1.0)
    with pytest.raises(offroad.InvalidParameterError):
        offroad.plan(t, (0, 0), (1, 1), max_time_ms=0.0)
    with pytest.raises(offroad.InvalidInputError):
        offroad.plan(t, (0.5, 0), (1, 1))


def test_plan_on_costmap_model_and_errors():
    cost = np.array([[1.0, 2.0, 1.0], [1.0, np.inf, 1.0], [1.0, 1.0, 1.0]])
    r = offroad.plan_on_costmap(cost, (0, 0), (2, 2))
    # No corner cutting around the blocked centre: down the left column, then along the bottom.
    assert r.cost_j == pytest.approx(4.0)
    assert r.cells.tolist() == [[0, 0], [1, 0], [2, 0], [2, 1], [2, 2]]
    r2 = offroad.plan_on_costmap(np.ones((3, 3)), (0, 0), (2, 2))
    assert r2.cost_j == pytest.approx(2 * np.sqrt(2))
    cut = np.ones((2, 2))
    cut[0, 1] = np.nan
    assert offroad.plan_on_costmap(
        cut, (0, 0), (1, 1), corner_cutting=True
    ).cost_j == pytest.approx(np.sqrt(2))
    assert offroad.plan_on_costmap(cut, (0, 0), (1, 1)).cost_j == pytest.approx(2.0)
    with pytest.raises(offroad.InvalidInputError, match="negative"):
        offroad.plan_on_costmap(-np.ones((3, 3)), (0, 0), (2, 2))
    with pytest.raises(offroad.StartBlockedError):
        offroad.plan_on_costmap(cost, (1, 1), (2, 2))
    with pytest.raises(offroad.InvalidInputError):
        offroad.plan_on_costmap(np.ones(5), (0, 0), (0, 4))


def test_threads_give_the_sequential_answers(paper_scenarios):
    sc = paper_scenarios[100]
    jobs = [(p, sc.start, sc.goal) for p in offroad.PLANNERS] * 4
    seq = [offroad.plan(sc.terrain, s, g, planner=p) for p, s, g in jobs]
    with ThreadPoolExecutor(max_workers=8) as pool:
        par = list(pool.map(lambda j: offroad.plan(sc.terrain, j[1], j[2], planner=j[0]), jobs))
    for a, b in zip(seq, par, strict=True):
        np.testing.assert_array_equal(a.cells, b.cells)
        assert a.cost_j == b.cost_j and a.search_nodes == b.search_nodes


def test_parallel_exact_search_finds_the_same_optimum():
    rng = np.random.default_rng(7)
    cost = rng.uniform(1.0, 10.0, (600, 600))
    cost[rng.random(cost.shape) < 0.1] = np.inf
    cost[0, 0] = cost[-1, -1] = 1.0
    one = offroad.plan_on_costmap(cost, (0, 0), (599, 599), record_closed=False, parallel=False)
    two = offroad.plan_on_costmap(cost, (0, 0), (599, 599), record_closed=False)
    assert two.cost_j == pytest.approx(one.cost_j, rel=1e-12)
    assert tuple(two.cells[0]) == (0, 0) and tuple(two.cells[-1]) == (599, 599)
    assert one.backward_nodes == 0
    assert two.backward_nodes > 0 or os.cpu_count() == 1  # the default: both ends on two threads
    for parallel in (False, True):  # both are deterministic: the same answer every run
        first = one if not parallel else two
        again = offroad.plan_on_costmap(
            cost, (0, 0), (599, 599), record_closed=False, parallel=parallel
        )
        np.testing.assert_array_equal(again.cells, first.cells)
        assert (again.search_nodes, again.backward_nodes) == (
            first.search_nodes,
            first.backward_nodes,
        )
        assert again.cost_j == first.cost_j

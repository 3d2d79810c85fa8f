"""Smoothing and metrics through the public API (issue 4)."""

from __future__ import annotations

import numpy as np
import offroad
import pytest

from tests.helpers import random_terrain


def recheck(terrain, sp, vehicle, clearance_cells=1.0):
    """An independent re-check of a smoothed path, sample by sample."""
    dx, dy = terrain.cell_size_m
    x0, y0 = terrain.dem.origin
    cells = terrain.dem.xy_to_cell(sp.xy)
    assert not terrain.impassable[cells[:, 0], cells[:, 1]].any(), (
        "a sample lies on an impassable cell"
    )
    assert np.abs(sp.curvature).max() <= vehicle.max_curvature_per_m * (1 + 1e-9)
    blocked = np.argwhere(terrain.impassable)
    if len(blocked):
        cx = x0 + (blocked[:, 1] + 0.5) * dx
        cy = y0 - (blocked[:, 0] + 0.5) * dy
        for x, y in sp.xy[:: max(1, len(sp.xy) // 400)]:
            d = np.hypot(cx - x, cy - y).min()
            assert d >= clearance_cells * max(dx, dy) - 1e-9, (
                "a sample is closer than the clearance"
            )
    steps = np.hypot(*np.diff(sp.xy, axis=0).T)
    assert steps.max() <= 0.1 + 1e-9
    np.testing.assert_allclose(np.diff(sp.s), steps, rtol=1e-6, atol=1e-9)


@pytest.mark.parametrize("smoother", offroad.SMOOTHERS)
@pytest.mark.parametrize("planner", offroad.PLANNERS)
def test_smoothed_paths_on_the_paper_map(paper_scenarios, planner, smoother):
    sc = paper_scenarios[100]
    vehicle = offroad.Vehicle()
    r = offroad.plan(sc.terrain, sc.start, sc.goal, planner=planner, smooth=True, smoother=smoother)
    sp = r.smoothed
    assert sp.smoother == smoother
    start_xy = sc.terrain.dem.cell_to_xy(np.array([sc.start]))[0]
    goal_xy = sc.terrain.dem.cell_to_xy(np.array([sc.goal]))[0]
    np.testing.assert_allclose(sp.xy[0], start_xy, atol=1e-9)
    np.testing.assert_allclose(sp.xy[-1], goal_xy, atol=1e-9)
    assert tuple(sp.key_cells[0]) == sc.start and tuple(sp.key_cells[-1]) == sc.goal
    assert set(r.times_ms) >= {"search", "filter", "smooth", "layers"}
    assert sp.feasible == (not sp.violations)
    if sp.feasible:
        recheck(sc.terrain, sp, vehicle)


@pytest.mark.parametrize("seed", range(8))
def test_feasible_is_never_claimed_falsely(seed):
    rng = np.random.default_rng(seed)
    t = random_terrain(rng, 30, 34, obstacle_fraction=0.06, relief_m=1.0)
    free = np.argwhere(~t.impassable)
    a, b = free[rng.choice(len(free), 2, replace=False)]
    try:
        r = offroad.plan(t, tuple(a), tuple(b), planner="optimal")
    except offroad.NoPathError:
        return
    for smoother in offroad.SMOOTHERS:
        sp = offroad.smooth(t, r, smoother=smoother)
        if sp.feasible:
            recheck(t, sp, offroad.Vehicle())
        else:
            kinds = {v.kind for v in sp.violations}
            assert kinds <= {"curvature", "clearance", "cost", "collision"}


def test_corner_in_a_one_cell_corridor_reports_a_violation():
    obstacles = np.ones((12, 12), dtype=bool)
    obstacles[2, 2:10] = False  # east along row 2
    obstacles[2:10, 9] = False  # then south along col 9
    t = offroad.Terrain(offroad.Dem(np.zeros((12, 12))), obstacles=obstacles)
    r = offroad.plan(t, (2, 2), (9, 9), planner="optimal")
    sp = offroad.smooth(t, r)
    assert not sp.feasible
    assert sp.violations
    cells = t.dem.xy_to_cell(sp.xy)
    assert not t.impassable[cells[:, 0], cells[:, 1]].any(), (
        "the smoothed path must not pass through a wall"
    )


def test_staircase_turn_angles():
    t = offroad.Terrain(offroad.Dem(np.zeros((8, 8))))
    diag_then_straight = np.array([[0, 0], [1, 1], [2, 2], [2, 3], [2, 4]])
    assert offroad.evaluate_cells(t, diag_then_straight).max_turn_deg == pytest.approx(
        45.0, abs=1e-12
    )
    right_angle = np.array([[0, 0], [0, 1], [1, 1], [1, 2], [2, 2]])
    assert offroad.evaluate_cells(t, right_angle).max_turn_deg == pytest.approx(90.0, abs=1e-12)
    straight = np.array([[3, 0], [3, 1], [3, 2]])
    m = offroad.evaluate_cells(t, straight)
    assert m.max_turn_deg == 0.0 and m.length_2d_m == pytest.approx(2.0)


def test_metrics_of_a_grid_path_match_the_plan(paper_scenarios):
    sc = paper_scenarios[50]
    r = offroad.plan(sc.terrain, sc.start, sc.goal, planner="ta-astar")
    m = offroad.evaluate(sc.terrain, r)
    assert m.terrain_cost == pytest.approx(r.terrain_cost, rel=1e-12)
    assert m.length_2d_m == pytest.approx(r.length_m, rel=1e-12)
    assert m.length_3d_m >= m.length_2d_m
    on_path = sc.terrain.slope_percent[r.cells[:, 0], r.cells[:, 1]]
    assert m.max_slope_percent == pytest.approx(on_path.max(), rel=1e-9)
    mw = offroad.evaluate(sc.terrain, r, risk_weight=0.5)
    assert mw.cost_j == pytest.approx(mw.terrain_cost + 0.5 * mw.risk, rel=1e-12)
    # World points give the same geometry as the cells they are centres of.
    mp = offroad.evaluate_xy(sc.terrain, r.xy)
    assert mp.length_2d_m == pytest.approx(m.length_2d_m, rel=1e-12)


def test_smoothing_bad_input():
    t = offroad.Terrain(offroad.Dem(np.zeros((6, 6))))
    with pytest.raises(offroad.InvalidInputError):
        offroad.smooth(t, np.zeros((0, 2), dtype=int))
    with pytest.raises(offroad.InvalidInputError):
        offroad.smooth(t, np.array([[0, 0], [0, 9]]))
    with pytest.raises(offroad.InvalidInputError):
        offroad.smooth(t, np.array([[0, 0], [0, 4]]))
    with pytest.raises(offroad.UnknownNameError):
        offroad.smooth(t, np.array([[0, 0], [0, 1]]), smoother="spline")


def test_evaluate_takes_results_and_says_what_arrays_hold():
    t = offroad.Terrain(offroad.Dem(np.zeros((6, 6)), cell_size_m=(2.0, 3.0), origin=(100.0, 50.0)))
    cells = np.array([[0, 0], [1, 1], [1, 2]])
    by_cells = offroad.evaluate_cells(t, cells)
    # (1,1) from (0,0) is hypot(2, 3) m, then one column: 2 m.
    assert by_cells.length_2d_m == pytest.approx(np.hypot(2.0, 3.0) + 2.0, rel=1e-12)
    by_xy = offroad.evaluate_xy(t, t.dem.cell_to_xy(cells))
    assert by_xy.length_2d_m == pytest.approx(by_cells.length_2d_m, rel=1e-12)
    # A bare array still works for one release, with a DeprecationWarning naming the call.
    with pytest.warns(DeprecationWarning, match="evaluate_cells"):
        assert offroad.evaluate(t, cells).length_2d_m == by_cells.length_2d_m
    with pytest.warns(DeprecationWarning, match="evaluate_xy"):
        offroad.evaluate(t, t.dem.cell_to_xy(cells))
    with pytest.raises(offroad.InvalidInputError, match="PlanResult or a SmoothedPath"):
        offroad.evaluate(t, "not a path")
    with pytest.raises(offroad.InvalidInputError, match="n x 2"):
        offroad.evaluate_xy(t, np.zeros((3, 3)))
    with pytest.raises(offroad.InvalidInputError, match="finite"):
        offroad.evaluate_xy(t, np.array([[0.0, np.nan]]))

"""Smoothing and metrics through the public API (issue 4)."""

from __future__ import annotations

import numpy as np
import offroad
import pytest

from tests.helpers import random_terrain


def edge_distance(terrain, xy):
    """Distance from each point of `xy` to the nearest impassable cell's square, m."""
    dx, dy = terrain.cell_size_m
    x0, y0 = terrain.dem.origin
    blocked = np.argwhere(terrain.impassable)
    if not len(blocked):
        return np.full(len(xy), np.inf)
    cx = x0 + (blocked[:, 1] + 0.5) * dx
    cy = y0 - (blocked[:, 0] + 0.5) * dy
    ex = np.maximum(np.abs(xy[:, :1] - cx) - dx / 2, 0.0)
    ey = np.maximum(np.abs(xy[:, 1:] - cy) - dy / 2, 0.0)
    return np.hypot(ex, ey).min(axis=1)


def recheck(terrain, sp, vehicle):
    """An independent re-check of a smoothed path, sample by sample: the footprint
    clearance is width/2 + safety distance from every impassable cell's edges."""
    cells = terrain.dem.xy_to_cell(sp.xy)
    assert not terrain.impassable[cells[:, 0], cells[:, 1]].any(), (
        "a sample lies on an impassable cell"
    )
    assert np.abs(sp.curvature).max() <= vehicle.max_curvature_per_m * (1 + 1e-9)
    d = edge_distance(terrain, sp.xy)
    assert d.min() >= vehicle.required_clearance_m - 1e-9, "a sample is inside the footprint"
    steps = np.hypot(*np.diff(sp.xy, axis=0).T)
    # The automatic spacing: a quarter of the smaller cell side.
    assert sp.sample_spacing_m == min(terrain.cell_size_m) / 4
    assert steps.max() <= sp.sample_spacing_m + 1e-9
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


# --- Feasible means the vehicle fits (issue #10 item 6) ------------------------------------


def _walled(dy):
    """3 × 30 flat cells of 1 m × `dy` m whose top row is impassable."""
    obstacles = np.zeros((3, 30), dtype=bool)
    obstacles[0] = True
    return offroad.Terrain(
        offroad.Dem(np.zeros((3, 30)), cell_size_m=(1.0, dy)), obstacles=obstacles
    )


@pytest.mark.parametrize("smoother", offroad.SMOOTHERS)
def test_clearance_is_measured_from_the_cell_edges(smoother):
    cells = np.array([[1, c] for c in range(2, 28)])
    narrow = offroad.Vehicle(width_m=1.0)  # needs 0.5 m
    # 0.8 m rows: the centres of row 1 are 0.4 m from the wall's edge.
    t = _walled(0.8)
    sp = offroad.smooth(t, cells, vehicle=narrow, smoother=smoother)
    assert not sp.feasible
    assert {v.kind for v in sp.violations} == {"clearance"}
    assert all(v.value == pytest.approx(0.4) and v.limit == 0.5 for v in sp.violations)
    assert offroad.evaluate(t, sp).min_clearance_m == pytest.approx(0.4, abs=1e-12)
    # 1.2 m rows: 0.6 m, feasible; a 0.2 m safety distance makes it 0.7 m and breaks it.
    t = _walled(1.2)
    sp = offroad.smooth(t, cells, vehicle=narrow, smoother=smoother)
    assert sp.feasible
    recheck(t, sp, narrow)
    margin = offroad.Vehicle(width_m=1.0, safety_distance_m=0.2)
    assert margin.required_clearance_m == pytest.approx(0.7)
    sp = offroad.smooth(t, cells, vehicle=margin, smoother=smoother)
    assert not sp.feasible and all(v.limit == pytest.approx(0.7) for v in sp.violations)


def test_the_wide_vehicle_of_the_issue_is_reported_infeasible_and_inflation_fixes_it(
    paper_scenarios,
):
    sc = paper_scenarios[200]
    wide = offroad.Vehicle(width_m=6.0)  # 3 m from every impassable edge
    r = offroad.plan(sc.terrain, sc.start, sc.goal, "ta-bvns", vehicle=wide, smooth=True)
    sp = r.smoothed
    clearance = [v for v in sp.violations if v.kind == "clearance"]
    assert not sp.feasible and clearance
    assert all(v.value < v.limit == 3.0 for v in clearance)
    assert offroad.evaluate(sc.terrain, sp, vehicle=wide).min_clearance_m < 3.0
    # The planners keep the footprint: no clearance violation is left.
    r = offroad.plan(
        sc.terrain, sc.start, sc.goal, "ta-bvns", vehicle=wide, smooth=True, inflate_by_vehicle=True
    )
    assert not [v for v in r.smoothed.violations if v.kind == "clearance"]
    assert offroad.evaluate(sc.terrain, r.smoothed, vehicle=wide).min_clearance_m >= 3.0 - 1e-9
    mask = offroad.planning.inflated_mask(sc.terrain, wide)
    assert not mask[r.cells[:, 0], r.cells[:, 1]].any()


@pytest.mark.parametrize(("dx", "dy"), [(1.0, 1.0), (0.7, 1.9), (2.5, 1.0)])
def test_the_inflated_mask_matches_a_brute_force_distance(dx, dy):
    rng = np.random.default_rng(int(10 * dx + dy))
    t = random_terrain(rng, 17, 13, dx=dx, dy=dy, obstacle_fraction=0.05)
    vehicle = offroad.Vehicle(width_m=2.0 + 2.0 * rng.random(), safety_distance_m=0.3)
    rows, cols = np.indices(t.impassable.shape)
    centres = t.dem.cell_to_xy(np.column_stack([rows.ravel(), cols.ravel()]))
    d = edge_distance(t, centres).reshape(t.impassable.shape)
    want = t.impassable | (d < vehicle.required_clearance_m - 1e-9)
    got = offroad.planning.inflated_mask(t, vehicle)
    assert got.dtype == bool and got.shape == t.impassable.shape
    np.testing.assert_array_equal(got, want)
    assert got.sum() > t.impassable.sum()


def test_inflation_by_hand_and_an_endpoint_inside_the_footprint():
    obstacles = np.zeros((7, 7), dtype=bool)
    obstacles[3, 3] = True
    t = offroad.Terrain(offroad.Dem(np.zeros((7, 7))), obstacles=obstacles)
    # 1 m: the 8 neighbours (0.5 m and 0.71 m away); the next ring is 1.5 m or more away.
    m = offroad.planning.inflated_mask(t, offroad.Vehicle())
    np.testing.assert_array_equal(
        np.argwhere(m), np.argwhere(np.abs(np.indices((7, 7)) - 3).max(0) <= 1)
    )
    with pytest.raises(offroad.StartBlockedError, match="footprint"):
        offroad.plan(t, (3, 4), (6, 6), "optimal", inflate_by_vehicle=True)
    with pytest.raises(offroad.GoalBlockedError, match="footprint"):
        offroad.plan(t, (0, 0), (2, 2), "ta-bvns", inflate_by_vehicle=True)
    r = offroad.plan(t, (0, 3), (6, 3), "optimal", inflate_by_vehicle=True)
    assert not m[r.cells[:, 0], r.cells[:, 1]].any()
    # A 1 m vehicle (0.5 m) fits beside the obstacle.
    offroad.plan(
        t, (3, 4), (6, 6), "optimal", vehicle=offroad.Vehicle(width_m=1.0), inflate_by_vehicle=True
    )


def test_clearance_cells_is_deprecated_and_has_no_effect():
    cells = np.array([[1, c] for c in range(2, 28)])
    t = _walled(1.2)
    narrow = offroad.Vehicle(width_m=1.0)
    with pytest.warns(DeprecationWarning, match="clearance_cells"):
        fp = offroad.FilterParams(clearance_cells=5.0)
    with pytest.warns(DeprecationWarning, match="footprint"):
        sp_params = offroad.SmoothParams(clearance_cells=0.0)
    a = offroad.smooth(t, cells, vehicle=narrow, filter_params=fp, smooth_params=sp_params)
    b = offroad.smooth(t, cells, vehicle=narrow)
    np.testing.assert_array_equal(a.xy, b.xy)
    assert a.feasible and b.feasible
    with pytest.raises(offroad.InvalidParameterError, match="clearance_cells"):
        offroad.FilterParams(clearance_cells=-1.0)


# --- Smoothing keeps what the planner won (issue #10 item 4) ---------------------------------


@pytest.mark.parametrize("smoother", offroad.SMOOTHERS)
@pytest.mark.parametrize("seed", [3, 4, 5])
def test_smoothed_optimal_paths_stay_feasible_and_within_ten_percent(seed, smoother):
    sc = offroad.scenarios.paper(50, seed=seed)
    r = offroad.plan(sc.terrain, sc.start, sc.goal, "optimal")
    grid = offroad.evaluate(sc.terrain, r).cost_j
    sp = offroad.smooth(sc.terrain, r, smoother=smoother)
    assert sp.feasible, [v.kind for v in sp.violations]
    recheck(sc.terrain, sp, offroad.Vehicle())
    j = offroad.evaluate(sc.terrain, sp).cost_j
    assert j <= 1.10 * grid, f"{j} vs {grid}"
    # The key polyline alone never costs more than the filter's allowance over the grid path.
    keys = offroad.evaluate_xy(sc.terrain, sc.terrain.dem.cell_to_xy(sp.key_cells)).cost_j
    assert keys <= offroad.FilterParams().cost_ratio_max * grid * (1 + 1e-9)


def test_cost_step_cells_is_deprecated_and_changes_nothing(paper_scenarios):
    sc = paper_scenarios[50]
    r = offroad.plan(sc.terrain, sc.start, sc.goal, planner="optimal")
    base = offroad.smooth(sc.terrain, r, filter_params=offroad.FilterParams())
    with pytest.warns(DeprecationWarning, match="cost_step_cells"):
        coarse = offroad.FilterParams(cost_step_cells=2.0)
    again = offroad.smooth(sc.terrain, r, filter_params=coarse)
    np.testing.assert_array_equal(again.key_cells, base.key_cells)
    np.testing.assert_array_equal(again.xy, base.xy)


def test_the_default_smoother_keeps_the_budget_on_ten_inflated_paper_maps():
    """The issue's budget on the ten 50 m maps with the default (G2) smoother and the
    footprint inflated: every smoothed `optimal` path feasible, J at most 10 % above the
    grid path's and the median at most 5 % (docs/smoothing.md has all 30 maps)."""
    assert offroad.DEFAULT_SMOOTHER == "g2"
    ratios = []
    for seed in range(10):
        sc = offroad.scenarios.paper(50, seed=seed)
        r = offroad.plan(sc.terrain, sc.start, sc.goal, "optimal", inflate_by_vehicle=True)
        sp = offroad.smooth(sc.terrain, r)
        assert sp.smoother == "g2" and sp.feasible, (seed, [v.kind for v in sp.violations])
        ratios.append(
            offroad.evaluate(sc.terrain, sp).cost_j / offroad.evaluate(sc.terrain, r).cost_j
        )
    assert max(ratios) <= 1.10 and float(np.median(ratios)) <= 1.05, ratios

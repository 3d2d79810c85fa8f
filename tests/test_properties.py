"""Property-based tests (hypothesis) of the public API on random small maps.

Random DEMs, obstacle masks, surfaces, cell sizes (square and not), starts and
goals, for every planner of `offroad.PLANNERS` and both smoothers:

- a found path starts at the start, ends at the goal, uses only allowed moves
  (8-neighbour; `ta-bvns` and `optimal` also the D10 two-cell moves), stays on
  passable cells, never cuts a corner, and every crossed cell of a long move
  is passable (`helpers.check_path`);
- `optimal`'s J is never beaten and equals a plain Dijkstra reference;
- `NoPathError` exactly when an independent 8-connected BFS with the corner
  rule (D4) says start and goal are disconnected;
- a smoothed path reported feasible passes the independent re-check of
  `test_smoothing.recheck` on every sample;
- layer invariants: a constant added to the DEM changes no slope, σ or
  roughness; a uniform ramp has zero roughness; slope, σ and roughness follow
  a 180° rotation of the DEM.

Deterministic: `derandomize=True`; the whole file runs in well under a minute.
"""

from __future__ import annotations

import warnings

import numpy as np
import offroad
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tests.helpers import check_path, connected, dijkstra_reference
from tests.test_smoothing import recheck

SETTINGS = settings(
    max_examples=60,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow],
)
LONG_MOVES = {"ta-bvns", "optimal", "bounded"}


@st.composite
def terrains(draw, max_side: int = 9):
    """A random small Terrain (relief, obstacles, surfaces incl. water/obstacle codes)."""
    rows = draw(st.integers(2, max_side))
    cols = draw(st.integers(2, max_side))
    dx = draw(st.sampled_from([1.0, 0.5, 2.0, 3.0]))
    dy = dx if draw(st.booleans()) else draw(st.sampled_from([0.5, 1.0, 2.5]))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    relief = draw(st.sampled_from([0.0, 0.5, 2.0]))
    z = rng.random((rows, cols)) * relief
    obstacles = rng.random((rows, cols)) < draw(st.sampled_from([0.0, 0.15, 0.3]))
    surface = rng.choice(8, size=(rows, cols), p=[0.15] * 6 + [0.05, 0.05])
    dem = offroad.Dem(z, cell_size_m=(dx, dy))
    with warnings.catch_warnings():
        # Random relief on random cells is not meant to fit the default settings; the
        # fit warnings have their own tests.
        warnings.simplefilter("ignore", offroad.fit.FitWarning)
        return offroad.Terrain(dem, surface=surface, obstacles=obstacles, seed=seed)


def endpoints(draw, terrain):
    free = np.argwhere(~terrain.impassable)
    if len(free) == 0:
        return None
    i = draw(st.integers(0, len(free) - 1))
    j = draw(st.integers(0, len(free) - 1))
    return tuple(map(int, free[i])), tuple(map(int, free[j]))


def test_bfs_reference_refuses_corner_touches() -> None:
    imp = np.array([[False, True], [True, False]])
    assert not connected(imp, (0, 0), (1, 1))
    imp[0, 1] = False
    assert connected(imp, (0, 0), (1, 1))


@settings(SETTINGS, max_examples=250)
@given(data=st.data(), terrain=terrains())
def test_every_planner_valid_path_or_no_path_exactly_when_disconnected(data, terrain) -> None:
    ends = endpoints(data.draw, terrain)
    if ends is None:
        return
    start, goal = ends
    reachable = connected(terrain.impassable, start, goal)
    costs = {}
    for planner in offroad.PLANNERS:
        try:
            r = offroad.plan(terrain, start, goal, planner=planner)
        except offroad.NoPathError:
            assert not reachable, f"{planner} missed a path {start} -> {goal}"
            continue
        assert reachable, f"{planner} found a path between disconnected cells"
        check_path(terrain, r, long_moves=planner in LONG_MOVES)
        assert tuple(r.cells[0]) == start and tuple(r.cells[-1]) == goal
        costs[planner] = r.cost_j
    if reachable:
        assert set(costs) == set(offroad.PLANNERS)
        ref = dijkstra_reference(terrain, start, goal)
        assert costs["optimal"] == pytest.approx(ref, rel=1e-9, abs=1e-9)
        for planner, j in costs.items():
            assert costs["optimal"] <= j * (1 + 1e-12) + 1e-12, f"{planner} beats optimal"


@settings(SETTINGS, max_examples=150)
@given(data=st.data(), terrain=terrains(max_side=12))
def test_feasible_smoothed_paths_pass_the_recheck(data, terrain) -> None:
    ends = endpoints(data.draw, terrain)
    if ends is None:
        return
    start, goal = ends
    planner = data.draw(st.sampled_from(offroad.PLANNERS))
    try:
        r = offroad.plan(terrain, start, goal, planner=planner)
    except offroad.NoPathError:
        return
    vehicle = offroad.Vehicle()
    for smoother in offroad.SMOOTHERS:
        sp = offroad.smooth(terrain, r, vehicle=vehicle, smoother=smoother)
        assert sp.feasible == (not sp.violations)
        start_xy = terrain.dem.cell_to_xy(np.array([start]))[0]
        goal_xy = terrain.dem.cell_to_xy(np.array([goal]))[0]
        np.testing.assert_allclose(sp.xy[0], start_xy, atol=1e-9)
        np.testing.assert_allclose(sp.xy[-1], goal_xy, atol=1e-9)
        if start == goal:
            assert len(sp.xy) == 1  # one sample; `recheck` needs two (its spacing test)
        elif sp.feasible:
            recheck(terrain, sp, vehicle)


@SETTINGS
@given(terrain=terrains(), offset=st.floats(-1000.0, 1000.0))
def test_a_constant_added_to_the_dem_changes_no_slope_sigma_or_roughness(terrain, offset) -> None:
    dem = terrain.dem
    shifted = offroad.Terrain(
        offroad.Dem(dem.elevation + offset, cell_size_m=dem.cell_size_m),
        surface=terrain.surface,
        obstacles=terrain.impassable,
        seed=terrain.seed,
    )
    for name in ("slope_percent", "sigma", "roughness"):
        np.testing.assert_allclose(
            shifted.layer(name), terrain.layer(name), atol=1e-9, err_msg=name
        )


@SETTINGS
@given(terrain=terrains())
def test_slope_sigma_and_roughness_follow_a_180_degree_rotation(terrain) -> None:
    dem = terrain.dem
    rotated = offroad.Terrain(offroad.Dem(dem.elevation[::-1, ::-1], cell_size_m=dem.cell_size_m))
    for name in ("slope_percent", "sigma", "roughness"):
        np.testing.assert_allclose(
            rotated.layer(name)[::-1, ::-1], terrain.layer(name), atol=1e-9, err_msg=name
        )


@SETTINGS
@given(
    rows=st.integers(3, 9),
    cols=st.integers(3, 9),
    dx=st.sampled_from([0.5, 1.0, 2.0]),
    dy=st.sampled_from([0.5, 1.0, 3.0]),
    gx=st.floats(-0.3, 0.3),
    gy=st.floats(-0.3, 0.3),
)
def test_a_uniform_ramp_has_zero_roughness_and_its_exact_slope(rows, cols, dx, dy, gx, gy) -> None:
    r, c = np.mgrid[0:rows, 0:cols]
    # gx: rise per metre east; gy: rise per metre north (row 0 is north, D1).
    z = gx * c * dx - gy * r * dy
    t = offroad.Terrain(offroad.Dem(z, cell_size_m=(dx, dy)))
    inner = (slice(1, -1), slice(1, -1))
    np.testing.assert_allclose(t.roughness[inner], 0.0, atol=1e-9)
    np.testing.assert_allclose(
        t.slope_percent[inner], 100.0 * np.hypot(gx, gy), rtol=1e-9, atol=1e-9
    )
    assert np.ptp(t.sigma[inner]) < 1e-9


@SETTINGS
@given(
    rows=st.integers(2, 8),
    cols=st.integers(2, 8),
    level=st.floats(-100.0, 100.0),
    dx=st.sampled_from([0.5, 1.0, 2.0]),
)
def test_a_flat_dem_has_no_slope_sigma_or_undulation(rows, cols, level, dx) -> None:
    t = offroad.Terrain(offroad.Dem(np.full((rows, cols), level), cell_size_m=dx))
    assert (t.slope_percent == 0.0).all() and (t.sigma == 0.0).all()
    assert not t.undulating.any() and not t.impassable.any()

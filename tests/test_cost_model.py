"""The crossed-cell cost model of D4 (issue #10) in the core, against the independent
reference `tests/reference_costs.py`: `optimal` is exact on it (24 and 8 moves), every
planner's J is the crossed-cell integral of its path, `evaluate_cells` and `evaluate_xy`
(of a smoothed path) integrate the same model, and the 24-move optimum is never worse than
the 8-move one."""

from __future__ import annotations

import itertools

import numpy as np
import offroad
import pytest

from tests import reference_costs as ref
from tests.helpers import random_terrain

REL = 1e-9


def _endpoints(terrain, rng):
    free = np.argwhere(~terrain.impassable)
    a, b = rng.choice(len(free), size=2, replace=False)
    return tuple(map(int, free[a])), tuple(map(int, free[b]))


def _case(seed: int):
    """A random terrain with non-square cells (every other seed), obstacles and relief,
    two passable endpoints, its reference layers and a positive risk weight."""
    rng = np.random.default_rng(1000 + seed)
    dx, dy = (1.0, 1.0) if seed % 3 == 0 else (1.7, 0.9) if seed % 3 == 1 else (0.8, 2.1)
    t = random_terrain(rng, 9 + seed % 5, 8 + seed % 4, dx=dx, dy=dy, obstacle_fraction=0.15)
    start, goal = _endpoints(t, rng)
    rw = [0.0, 1e-3, 0.05][seed % 3]
    return t, ref.as_layers(t), start, goal, rw


def _local_to_ref(local: np.ndarray) -> np.ndarray:
    """The core's local frame (x east, y north, origin top-left) to the reference's (y south)."""
    return np.column_stack([local[:, 0], -local[:, 1]])


@pytest.mark.parametrize("seed", range(16))
def test_optimal_is_exact_on_the_crossed_cell_cost(seed):
    t, lay, start, goal, rw = _case(seed)
    best = {}
    for moves in (24, 8):
        want = float(ref.dijkstra(lay, start, t.cell_size_m, moves, rw)[goal])
        if not np.isfinite(want):
            with pytest.raises(offroad.NoPathError):
                offroad.plan(t, start, goal, "optimal", risk_weight=rw, optimal_neighbourhood=moves)
            continue
        r = offroad.plan(t, start, goal, "optimal", risk_weight=rw, optimal_neighbourhood=moves)
        assert r.cost_j == pytest.approx(want, rel=REL), moves
        assert r.search_cost == pytest.approx(want, rel=REL), moves
        cells = [tuple(map(int, c)) for c in r.cells]
        assert max(
            max(abs(b[0] - a[0]), abs(b[1] - a[1])) for a, b in itertools.pairwise(cells)
        ) <= (2 if moves == 24 else 1)
        assert all(ref.move_allowed(lay, a, b) for a, b in itertools.pairwise(cells))
        best[moves] = r.cost_j
    if best:
        assert len(best) == 2, "8 and 24 moves reach the same cells"
        assert best[24] <= best[8] * (1 + 1e-12)


@pytest.mark.parametrize("seed", range(10))
def test_every_planners_j_is_the_crossed_cell_integral_of_its_path(seed):
    t, lay, start, goal, rw = _case(seed)
    if not np.isfinite(ref.dijkstra(lay, start, t.cell_size_m, 8, 0.0)[goal]):
        pytest.skip("no path on this map")
    best = offroad.plan(t, start, goal, "optimal", risk_weight=rw).cost_j
    for name in offroad.PLANNERS:
        r = offroad.plan(t, start, goal, name, risk_weight=rw)
        cells = [tuple(map(int, c)) for c in r.cells]
        terrain, risk, j = ref.path_cost(lay, cells, t.cell_size_m, rw)
        assert r.terrain_cost == pytest.approx(terrain, rel=REL), name
        assert r.risk == pytest.approx(risk, rel=REL, abs=1e-12), name
        assert r.cost_j == pytest.approx(j, rel=REL), name
        assert r.cost_j >= best * (1 - 1e-12), f"{name} beat optimal"
        m = offroad.evaluate_cells(t, r.cells, risk_weight=rw)
        assert m.terrain_cost == pytest.approx(terrain, rel=REL), name
        assert m.risk == pytest.approx(risk, rel=REL, abs=1e-12), name
        assert m.cost_j == pytest.approx(j, rel=REL), name


@pytest.mark.parametrize("seed", range(8))
@pytest.mark.parametrize("smoother", ["bezier", "g2"])
def test_evaluate_xy_of_a_smoothed_path_is_the_curve_integral(seed, smoother):
    t, lay, start, goal, rw = _case(seed)
    if not np.isfinite(ref.dijkstra(lay, start, t.cell_size_m, 24, 0.0)[goal]):
        pytest.skip("no path on this map")
    r = offroad.plan(t, start, goal, "optimal", smooth=True, smoother=smoother)
    xy = r.smoothed.xy
    m = offroad.evaluate_xy(t, xy, risk_weight=rw)
    local = _local_to_ref(t.dem.xy_to_local(np.asarray(xy, dtype=np.float64)))
    terrain, risk, j = ref.curve_cost(lay, local, t.cell_size_m, rw)
    assert m.risk == pytest.approx(risk, rel=REL, abs=1e-12)
    # A path that drives on an impassable cell costs infinity in the core (the reference
    # does not check passability); a feasible one never does.
    if r.smoothed.feasible or np.isfinite(m.terrain_cost):
        assert m.terrain_cost == pytest.approx(terrain, rel=REL)
        assert m.cost_j == pytest.approx(j, rel=REL)
    # The grid path as points of cell centres: the curve integral is the grid rule.
    centres = t.dem.cell_to_xy(r.cells)
    on_centres = offroad.evaluate_xy(t, centres)  # r planned with risk_weight 0
    assert on_centres.cost_j == pytest.approx(r.cost_j, rel=REL)


def test_a_random_polyline_is_the_curve_integral():
    rng = np.random.default_rng(7)
    # Gentle relief and no obstacles: every cell passable, so every polyline is finite.
    t = random_terrain(rng, 9, 11, dx=1.7, dy=0.9, obstacle_fraction=0.0, relief_m=0.2)
    assert not t.impassable.any()
    lay = ref.as_layers(t)
    rows, cols = t.shape
    dx, dy = t.cell_size_m
    for _ in range(30):
        n = int(rng.integers(2, 7))
        local = np.column_stack(
            [rng.uniform(0.01, cols * dx - 0.01, n), -rng.uniform(0.01, rows * dy - 0.01, n)]
        )
        m = offroad.evaluate_xy(t, t.dem.local_to_xy(local), risk_weight=0.5)
        terrain, risk, j = ref.curve_cost(lay, _local_to_ref(local), t.cell_size_m, 0.5)
        assert m.terrain_cost == pytest.approx(terrain, rel=REL)
        assert m.risk == pytest.approx(risk, rel=REL, abs=1e-12)
        assert m.cost_j == pytest.approx(j, rel=REL)


@pytest.mark.parametrize("size", [50, 100, 200])
def test_the_24_move_optimum_is_not_above_the_8_move_one_on_the_paper_maps(size):
    """The issue's regression: on the 200 m paper map (seed 0) the 24-move optimum used to
    report 689.7 while the cells it crossed cost 835.8, above the 8-move optimum (757.1)."""
    sc = offroad.scenarios.paper(size)
    lay = ref.as_layers(sc.terrain)
    r24 = offroad.plan(sc.terrain, sc.start, sc.goal, "optimal")
    r8 = offroad.plan(sc.terrain, sc.start, sc.goal, "optimal", optimal_neighbourhood=8)
    for r in (r24, r8):
        cells = [tuple(map(int, c)) for c in r.cells]
        assert r.cost_j == pytest.approx(
            ref.path_cost(lay, cells, sc.terrain.cell_size_m)[2], rel=REL
        )
    assert r24.cost_j <= r8.cost_j
    if size == 200:
        # A one-cell move pays what it crosses under either reading: the 8-move optimum is
        # that of the previous release (755.82); the 24-move one, which reported 689.70
        # there, now pays its crossed cells and is cheaper than the 8-move one for real.
        assert r8.cost_j == pytest.approx(755.8194389081425, rel=1e-12)
        assert r24.cost_j == pytest.approx(748.0498794376863, rel=1e-9)


def test_polylines_on_grid_lines_and_corners_are_the_curve_integral():
    """Vertices on the half-cell lattice: segments run along grid lines (half/half to both
    sides, the climb averaged over the sides), through corners (zero length there) and
    their look-ahead points land on boundaries; the core still equals the reference."""
    rng = np.random.default_rng(11)
    t = random_terrain(rng, 8, 9, dx=1.5, dy=0.75, obstacle_fraction=0.0, relief_m=0.2)
    assert not t.impassable.any()
    lay = ref.as_layers(t)
    rows, cols = t.shape
    dx, dy = t.cell_size_m
    for _ in range(60):
        n = int(rng.integers(2, 7))
        # Multiples of half a cell, inside the map.
        u = rng.integers(1, 2 * cols, n) * 0.5 * dx
        v = rng.integers(1, 2 * rows, n) * 0.5 * dy
        # Often keep a coordinate, so the segment runs along a line.
        for k in range(1, n):
            if rng.random() < 0.5:
                u[k] = u[k - 1]
            elif rng.random() < 0.5:
                v[k] = v[k - 1]
        ref_pts = np.column_stack([u, v])
        local = np.column_stack([u, -v])
        m = offroad.evaluate_xy(t, t.dem.local_to_xy(local), risk_weight=0.3)
        terrain, risk, j = ref.curve_cost(lay, ref_pts, t.cell_size_m, 0.3)
        assert m.terrain_cost == pytest.approx(terrain, rel=REL), ref_pts.tolist()
        assert m.risk == pytest.approx(risk, rel=REL, abs=1e-12), ref_pts.tolist()
        assert m.cost_j == pytest.approx(j, rel=REL)

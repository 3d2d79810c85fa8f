"""Result types say what they hold: metres and CRS coordinates on every DEM,
`PlanOptions` accepted by `plan`, `cost_j` with its deprecated alias."""

from __future__ import annotations

import dataclasses

import numpy as np
import offroad
import pytest


def _geographic_terrain():
    # 0.001° cells at 45° N: 78.85 m east-west, 111.1 m north-south (given explicitly).
    z = np.zeros((6, 8))
    dem = offroad.Dem(
        z, cell_size_m=(78.85, 111.1), origin=(10.0, 45.0), crs="EPSG:4326", crs_cell_size=0.001
    )
    # ρ = 8 m and 20 m reach no neighbour of these cells: the fit warnings say so.
    with pytest.warns(offroad.FitWarning) as seen:
        terrain = offroad.Terrain(dem)
    assert {w.message.parameter for w in seen} == {"rho_obs_m", "rho_und_m"}  # type: ignore[union-attr]
    return terrain


def test_length_is_metres_on_a_geographic_dem():
    t = _geographic_terrain()
    r = offroad.plan(t, (0, 0), (5, 7), planner="optimal", optimal_neighbourhood=8)
    d = np.diff(r.cells.astype(float), axis=0)
    by_hand = np.hypot(d[:, 1] * 78.85, d[:, 0] * 111.1).sum()
    assert r.length_m == pytest.approx(by_hand, rel=1e-12)
    assert r.length_m > 500.0  # metres, not the ~0.009 degrees the xy span
    # xy stays in the CRS (degrees here): the cell centres.
    np.testing.assert_allclose(r.xy, t.dem.cell_to_xy(r.cells))
    # The metrics agree (they integrate in metres too).
    assert offroad.evaluate(t, r).length_2d_m == pytest.approx(r.length_m, rel=1e-12)


def test_plan_accepts_plan_options_and_overrides():
    sc = offroad.scenarios.paper(50)
    opts = offroad.PlanOptions(planner="optimal", optimal_neighbourhood=8)
    a = offroad.plan(sc.terrain, sc.start, sc.goal, options=opts)
    b = offroad.plan(sc.terrain, sc.start, sc.goal, planner="optimal", optimal_neighbourhood=8)
    assert a.planner == "optimal" and a.options == opts
    assert a.cost_j == b.cost_j and np.array_equal(a.cells, b.cells)
    # An override replaces one field of the given options; the explicit planner wins.
    c = offroad.plan(sc.terrain, sc.start, sc.goal, "ta-astar", options=opts, max_expansions=10**6)
    assert c.planner == "ta-astar" and c.options is not None
    assert c.options.max_expansions == 10**6 and c.options.optimal_neighbourhood == 8
    # The given options' safety distance is kept (the vehicle does not override it).
    wide = dataclasses.replace(opts, safety_distance_m=3.0)
    w = offroad.plan(
        sc.terrain, sc.start, sc.goal, options=wide, vehicle=offroad.Vehicle(width_m=1.0)
    )
    assert w.options is not None and w.options.safety_distance_m == 3.0
    # Without options the vehicle's half width is the D8 safety distance.
    v = offroad.plan(sc.terrain, sc.start, sc.goal, vehicle=offroad.Vehicle(width_m=3.0))
    assert v.options is not None and v.options.safety_distance_m == 1.5
    with pytest.raises(offroad.InvalidParameterError, match="unknown plan option"):
        offroad.plan(sc.terrain, sc.start, sc.goal, options=opts, bogus=1)
    with pytest.raises(offroad.InvalidParameterError, match=r"must be an offroad\.PlanOptions"):
        offroad.plan(sc.terrain, sc.start, sc.goal, options={"planner": "optimal"})  # type: ignore[arg-type]


def test_cost_j_and_its_deprecated_alias():
    sc = offroad.scenarios.paper(50)
    r = offroad.plan(sc.terrain, sc.start, sc.goal, planner="astar-3d")
    with pytest.warns(DeprecationWarning, match="cost_j"):
        assert r.cost_J == r.cost_j
    m = offroad.evaluate(sc.terrain, r)
    with pytest.warns(DeprecationWarning, match="cost_j"):
        assert m.cost_J == m.cost_j
    assert not hasattr(r, "found")
    with pytest.raises(AttributeError):
        r.cost_J = 1.0  # type: ignore[misc]


def test_path_length_by_hand():
    cells = np.array([[0, 0], [0, 1], [1, 2], [3, 3]])
    # 2 m east, then hypot(2, 5), then the knight hypot(2, 10).
    want = 2.0 + np.hypot(2.0, 5.0) + np.hypot(2.0, 10.0)
    assert offroad.planning.path_length_m(cells, (2.0, 5.0)) == pytest.approx(want, rel=1e-15)
    assert offroad.planning.path_length_m(cells[:1], (2.0, 5.0)) == 0.0


def test_costmap_lengths_are_metres():
    # A 5 x 5 unit-cost raster corner to corner: 4 diagonals.
    cost = np.ones((5, 5))
    one = offroad.plan_on_costmap(cost, (0, 0), (4, 4))
    assert one.length_m == pytest.approx(4 * np.sqrt(2.0), rel=1e-15)
    two = offroad.plan_on_costmap(cost, (0, 0), (4, 4), cell_size_m=2.0)
    assert two.length_m == pytest.approx(8 * np.sqrt(2.0), rel=1e-15)
    assert two.cost_j == pytest.approx(8 * np.sqrt(2.0), rel=1e-12)
    np.testing.assert_allclose(two.xy[-1], [9.0, -9.0])
    # Non-square cells (dx, dy) = (1, 3): going along a row is cheaper per cell.
    r = offroad.plan_on_costmap(np.ones((3, 7)), (1, 0), (1, 6), cell_size_m=(1.0, 3.0))
    assert r.length_m == pytest.approx(6.0) and r.cost_j == pytest.approx(6.0)
    c = offroad.plan_on_costmap(np.ones((7, 3)), (0, 1), (6, 1), cell_size_m=(1.0, 3.0))
    assert c.length_m == pytest.approx(18.0) and c.cost_j == pytest.approx(18.0)
    for bad in (0.0, -1.0, (1.0,), (1.0, np.inf), "x"):
        with pytest.raises(offroad.InvalidParameterError, match="cell_size_m"):
            offroad.plan_on_costmap(cost, (0, 0), (4, 4), cell_size_m=bad)  # type: ignore[arg-type]


def test_costmap_on_metre_cells_equals_an_independent_dijkstra():
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import dijkstra

    rng = np.random.default_rng(5)
    rows, cols, (dx, dy) = 9, 11, (2.0, 0.5)
    cost = rng.uniform(1.0, 4.0, size=(rows, cols))
    cost[rng.random((rows, cols)) < 0.15] = np.inf
    cost[0, 0] = cost[-1, -1] = 1.0
    src, dst, w = [], [], []
    for r in range(rows):
        for c in range(cols):
            for dr in (-1, 0, 1):
                for dc in (-1, 0, 1):
                    rr, cc = r + dr, c + dc
                    if (dr, dc) == (0, 0) or not (0 <= rr < rows and 0 <= cc < cols):
                        continue
                    if not (np.isfinite(cost[r, c]) and np.isfinite(cost[rr, cc])):
                        continue
                    if dr and dc and not (np.isfinite(cost[r, cc]) and np.isfinite(cost[rr, c])):
                        continue
                    src.append(r * cols + c)
                    dst.append(rr * cols + cc)
                    w.append(np.hypot(dc * dx, dr * dy) * (cost[r, c] + cost[rr, cc]) / 2)
    graph = csr_matrix((w, (src, dst)), shape=(rows * cols, rows * cols))
    want = dijkstra(graph, indices=0)[-1]
    got = offroad.plan_on_costmap(cost, (0, 0), (rows - 1, cols - 1), cell_size_m=(dx, dy))
    assert np.isfinite(want)
    assert got.cost_j == pytest.approx(want, rel=1e-9)

"""Accumulated-cost surfaces and corridors (issue #13 item 1): `cost_surface`
equals an independent Dijkstra (forward and backward, heading limits, both move
sets) and `optimal`'s J; `path_to` re-sums to it; several sources give the
per-cell minimum and the right allocation; targets and `max_cost` stop early
without changing a settled value; `corridor` holds exactly the cells through
which some path stays within the tolerance; `cost_surface_on_costmap` equals
Whitebox Workflows' `cost_distance` and scikit-image's `MCP_Geometric` (corner
cutting) and `plan_on_costmap` (the corner rule)."""

from __future__ import annotations

import warnings

import numpy as np
import offroad
import pytest
from offroad.surface import NO_DIRECTION, NO_SOURCE, STEPS_8, STEPS_24

from tests import reference_costs as ref
from tests.helpers import random_terrain
from tests.test_router import LIMITS, _reverse_dijkstra

RTOL = 1e-9


def _terrain(seed: int, rows: int = 13, cols: int = 16, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", offroad.fit.FitWarning)
        return random_terrain(np.random.default_rng(seed), rows, cols, **kw)


def _passable(t, rng, n):
    cells = np.argwhere(~t.impassable)
    return [tuple(int(v) for v in cells[i]) for i in rng.choice(len(cells), n, replace=False)]


def _close(got, want):
    finite = np.isfinite(want)
    assert np.array_equal(np.isfinite(got), finite)
    np.testing.assert_allclose(got[finite], want[finite], rtol=RTOL, atol=1e-12)


# --- hand-checkable ------------------------------------------------------------------


def test_unit_costmap_by_hand():
    s = offroad.cost_surface_on_costmap(np.ones((3, 3)), (0, 0), corner_cutting=True)
    r2 = np.sqrt(2.0)
    want = [[0, 1, 2], [1, r2, 1 + r2], [2, 1 + r2, 2 * r2]]
    np.testing.assert_allclose(s.cost, want, rtol=0, atol=1e-15)
    assert s.steps == STEPS_8
    # Every direction steps back toward the corner: W on row 0, N on column 0, NW inside.
    assert s.direction[0, 0] == NO_DIRECTION
    assert [STEPS_8[d] for d in s.direction[0, 1:]] == [(0, -1), (0, -1)]
    assert [STEPS_8[d] for d in s.direction[1:, 0]] == [(-1, 0), (-1, 0)]
    assert STEPS_8[s.direction[2, 2]] == (-1, -1)
    assert s.trace((2, 2)).tolist() == [[2, 2], [1, 1], [0, 0]]
    assert (s.source_index == 0).all()
    p = s.path_to((2, 2))
    assert p.cells.tolist() == [[0, 0], [1, 1], [2, 2]]
    assert p.cost_j == pytest.approx(2 * r2, abs=1e-15) and p.gap_bound == pytest.approx(0.0)


def test_two_sources_and_a_wall_by_hand():
    # 1 x 7 row, cost 3 in the middle: (0, 3) is 1 + 2 = 3 from the left and
    # 1 + 1 + 2 = ... the halves: left 0.5+1+1+2=... computed exactly below.
    cost = np.array([[1.0, 1.0, 1.0, 3.0, 1.0, 1.0, 1.0]])
    s = offroad.cost_surface_on_costmap(cost, [(0, 0), (0, 6)], cell_size_m=2.0)
    # d(c_a + c_b)/2 with d = 2: steps between ones cost 2, into/out of the 3 cost 4.
    np.testing.assert_allclose(s.cost[0], [0, 2, 4, 8, 4, 2, 0])
    assert s.source_index[0].tolist()[:3] == [0, 0, 0] and s.source_index[0].tolist()[4:] == [
        1,
        1,
        1,
    ]
    assert s.source_index[0, 3] in (0, 1)
    blocked = cost.copy()
    blocked[0, 3] = np.nan
    s = offroad.cost_surface_on_costmap(blocked, (0, 0))
    assert np.isinf(s.cost[0, 3:]).all() and (s.direction[0, 3:] == NO_DIRECTION).all()
    assert (s.source_index[0, 3:] == NO_SOURCE).all()


# --- terrain: against an independent Dijkstra and optimal ----------------------------


@pytest.mark.parametrize(
    ("seed", "moves", "limited"), [(0, 24, False), (1, 8, False), (2, 24, True), (3, 8, True)]
)
def test_surface_equals_an_independent_dijkstra(seed, moves, limited):
    t = _terrain(seed, dx=1.5, dy=1.0)
    rw = 0.5
    vehicle = offroad.Vehicle(**LIMITS) if limited else offroad.Vehicle()
    limits = LIMITS if limited else None
    rng = np.random.default_rng(seed)
    (a,) = _passable(t, rng, 1)
    kw = dict(vehicle=vehicle, risk_weight=rw, optimal_neighbourhood=moves)
    fwd = offroad.cost_surface(t, a, **kw)
    _close(fwd.cost, ref.dijkstra(t, a, t.cell_size_m, moves, rw, limits))
    bwd = offroad.cost_surface(t, a, backward=True, **kw)
    _close(bwd.cost, _reverse_dijkstra(t, a, moves, rw, limits))
    assert fwd.steps == (STEPS_24 if moves == 24 else STEPS_8)
    # Every settled cell's path re-sums to its cost, and equals optimal's J.
    for b in _passable(t, rng, 6):
        if not np.isfinite(fwd.cost[b]):
            with pytest.raises(offroad.NoPathError):
                offroad.plan(
                    t, a, b, "optimal", vehicle=vehicle, risk_weight=rw, optimal_neighbourhood=moves
                )
            continue
        r = offroad.plan(
            t, a, b, "optimal", vehicle=vehicle, risk_weight=rw, optimal_neighbourhood=moves
        )
        assert fwd.cost[b] == pytest.approx(r.cost_j, rel=RTOL)
        p = fwd.path_to(b)
        assert tuple(p.cells[0]) == a and tuple(p.cells[-1]) == b
        assert p.cost_j == pytest.approx(r.cost_j, rel=RTOL)
        assert not t.impassable[p.cells[:, 0], p.cells[:, 1]].any()
        q = bwd.path_to(b)
        assert tuple(q.cells[0]) == b and tuple(q.cells[-1]) == a
        assert q.cost_j == pytest.approx(bwd.cost[b], rel=RTOL)


def test_inflated_surface_is_optimal_on_the_inflated_mask():
    sc = offroad.scenarios.paper(50)
    t = sc.terrain
    s = offroad.cost_surface(t, sc.start, inflate_by_vehicle=True)
    r = offroad.plan(t, sc.start, sc.goal, "optimal", inflate_by_vehicle=True)
    assert s.cost[sc.goal] == pytest.approx(r.cost_j, rel=RTOL)
    mask = offroad.planning.inflated_mask(t)
    assert np.isinf(s.cost[mask]).all()


def test_several_sources_take_the_minimum_and_allocate():
    t = _terrain(5, 15, 15, obstacle_fraction=0.1)
    rng = np.random.default_rng(5)
    srcs = _passable(t, rng, 3)
    s = offroad.cost_surface(t, srcs)
    singles = np.stack([offroad.cost_surface(t, c).cost for c in srcs])
    _close(s.cost, singles.min(axis=0))
    settled = np.isfinite(s.cost)
    owner = s.source_index[settled]
    np.testing.assert_allclose(
        singles[owner, *np.nonzero(settled)], s.cost[settled], rtol=RTOL, atol=1e-12
    )
    assert (s.source_index[~settled] == NO_SOURCE).all()
    for k, c in enumerate(srcs):
        assert s.cost[c] == 0.0 and s.source_index[c] == k and s.direction[c] == NO_DIRECTION
    # A boolean mask of sources is the same as the list (row-major order).
    mask = np.zeros(t.shape, bool)
    for c in srcs:
        mask[c] = True
    m = offroad.cost_surface(t, mask)
    np.testing.assert_array_equal(m.cost, s.cost)


def test_targets_and_budget_stop_early_without_changing_settled_values():
    sc = offroad.scenarios.paper(50)
    t = sc.terrain
    full = offroad.cost_surface(t, sc.start)
    part = offroad.cost_surface(t, sc.start, targets=[sc.goal])
    assert part.settled < full.settled
    assert part.cost[sc.goal] == full.cost[sc.goal]
    done = np.isfinite(part.cost)
    np.testing.assert_array_equal(part.cost[done], full.cost[done])
    budget = float(full.cost[sc.goal]) / 2
    b = offroad.cost_surface(t, sc.start, max_cost=budget)
    want = np.where(full.cost <= budget, full.cost, np.inf)
    np.testing.assert_array_equal(b.cost, want)
    assert (b.direction[np.isinf(b.cost)] == NO_DIRECTION).all()


# --- corridors ------------------------------------------------------------------------


@pytest.mark.parametrize("tolerance", [0.0, 0.05, 0.3])
def test_corridor_holds_exactly_the_cells_of_near_optimal_paths(tolerance):
    t = _terrain(7, 12, 14, obstacle_fraction=0.15)
    rng = np.random.default_rng(7)
    a, b = _passable(t, rng, 2)
    try:
        j_star = offroad.plan(t, a, b, "optimal").cost_j
    except offroad.NoPathError:
        pytest.skip("the random map disconnects a and b")
    c = offroad.corridor(t, a, b, tolerance)
    assert c.dtype == np.bool_ and c.shape == t.shape and c[a] and c[b]
    r = offroad.plan(t, a, b, "optimal")
    assert c[r.cells[:, 0], r.cells[:, 1]].all()
    # Independently: the best path through v costs J(a, v) + J(v, b) (two optimal plans).
    budget = (1 + tolerance) * j_star
    for v in map(tuple, np.argwhere(~t.impassable)):
        try:
            through = (
                offroad.plan(t, a, v, "optimal").cost_j + offroad.plan(t, v, b, "optimal").cost_j
            )
        except offroad.NoPathError:
            through = np.inf
        if abs(through - budget) > 1e-9 * budget:
            assert c[v] == (through <= budget), (v, through, budget)


def test_corridor_errors():
    sc = offroad.scenarios.paper(50)
    with pytest.raises(offroad.InvalidParameterError, match="tolerance"):
        offroad.corridor(sc.terrain, sc.start, sc.goal, -0.1)
    t = _terrain(9, 6, 6, obstacle_fraction=0.0)
    imp = np.zeros(t.shape, bool)
    imp[:, 3] = True
    walled = offroad.Terrain(t.dem, obstacles=imp)
    with pytest.raises(offroad.NoPathError):
        offroad.corridor(walled, (0, 0), (0, 5))


# --- cost rasters: Whitebox, scikit-image, plan_on_costmap ---------------------------


def _raster(rng, shape=(37, 41), holes=0.05):
    cost = rng.uniform(0.2, 5.0, shape)
    cost[rng.random(shape) < holes] = np.nan
    return cost


def test_costmap_equals_scikit_image_mcp_geometric():
    graph = pytest.importorskip("skimage.graph")
    rng = np.random.default_rng(11)
    cost = _raster(rng)
    srcs = [(3, 4), (30, 35)]
    for c in srcs:
        cost[c] = 1.0
    for sampling in [(1.0, 1.0), (2.0, 3.0)]:
        s = offroad.cost_surface_on_costmap(
            cost, srcs, cell_size_m=sampling[::-1], corner_cutting=True
        )
        mcp = graph.MCP_Geometric(
            np.where(np.isnan(cost), np.inf, cost), fully_connected=True, sampling=sampling
        )
        want, _ = mcp.find_costs(srcs)
        _close(s.cost, np.asarray(want))


def test_costmap_equals_whitebox_cost_distance(tmp_path):
    wbw = pytest.importorskip("whitebox_workflows")
    import rasterio
    from affine import Affine

    rng = np.random.default_rng(12)
    cost = _raster(rng, holes=0.04)
    srcs = [(5, 7), (25, 30), (33, 2)]
    src = np.zeros(cost.shape)
    for c in srcs:
        cost[c] = 1.0
        src[c] = 1.0
    nodata = -9999.0
    profile = dict(
        driver="GTiff",
        height=cost.shape[0],
        width=cost.shape[1],
        count=1,
        dtype="float64",
        crs="EPSG:32633",
        transform=Affine(2.5, 0.0, 500000.0, 0.0, -2.5, 4100000.0),
        nodata=nodata,
    )
    for name, a in (("cost.tif", np.where(np.isnan(cost), nodata, cost)), ("src.tif", src)):
        with rasterio.open(tmp_path / name, "w", **profile) as ds:
            ds.write(a, 1)
    wbe = wbw.WbEnvironment()
    acc, back = wbe.cost_distance(
        wbe.read_raster(str(tmp_path / "src.tif")), wbe.read_raster(str(tmp_path / "cost.tif"))
    )
    want = acc.to_numpy()
    s = offroad.cost_surface_on_costmap(cost, srcs, cell_size_m=2.5, corner_cutting=True)
    ok = np.isfinite(s.cost)
    np.testing.assert_allclose(s.cost[ok], want[ok], rtol=RTOL, atol=1e-12)
    assert (np.isnan(cost) | ~np.isfinite(s.cost) == ~ok).all()
    # Whitebox backlinks: 1 NE, 2 E, 4 SE, 8 S, 16 SW, 32 W, 64 NW, 128 N (0 at sources).
    code = {
        (-1, 1): 1,
        (0, 1): 2,
        (1, 1): 4,
        (1, 0): 8,
        (1, -1): 16,
        (0, -1): 32,
        (-1, -1): 64,
        (-1, 0): 128,
    }
    links = back.to_numpy()
    inner = ok & (s.direction != NO_DIRECTION)
    ours = np.array([code[STEPS_8[d]] for d in s.direction[inner]])
    assert (
        ours == links[inner]
    ).mean() > 0.99  # equal but where exact cost ties pick another parent


def test_costmap_corner_rule_equals_plan_on_costmap():
    rng = np.random.default_rng(13)
    cost = _raster(rng, (20, 23), holes=0.15)
    cost[0, 0] = 1.0
    s = offroad.cost_surface_on_costmap(cost, (0, 0), cell_size_m=(1.5, 2.0))
    for goal in map(tuple, np.argwhere(np.isfinite(cost))[::17]):
        if np.isfinite(s.cost[goal]):
            r = offroad.plan_on_costmap(cost, (0, 0), goal, cell_size_m=(1.5, 2.0))
            assert s.cost[goal] == pytest.approx(r.cost_j, rel=RTOL)
            assert s.path_to(goal).cost_j == pytest.approx(r.cost_j, rel=RTOL)
        else:
            with pytest.raises(offroad.NoPathError):
                offroad.plan_on_costmap(cost, (0, 0), goal, cell_size_m=(1.5, 2.0))


# --- bad input ------------------------------------------------------------------------


def test_bad_input_is_a_typed_error():
    sc = offroad.scenarios.paper(50)
    t = sc.terrain
    blocked = tuple(int(v) for v in np.argwhere(t.impassable)[0])
    cases = [
        (
            (t, (60, 3)),
            offroad.InvalidInputError,
            r"source 0 \(60, 3\) is outside the map of 50 rows x 50 columns",
        ),
        ((t, [sc.start, (-1, 0)]), offroad.InvalidInputError, r"source 1 \(-1, 0\) is outside"),
        ((t, blocked), offroad.InvalidInputError, "source 0 .* is impassable"),
        ((t, []), offroad.InvalidInputError, "sources must be"),
        (
            (t, np.zeros((3, 3), bool)),
            offroad.InvalidInputError,
            "mask must have the raster's shape",
        ),
        ((t, (1.5, 2)), offroad.InvalidInputError, "pair of integers"),
    ]
    for args, exc, msg in cases:
        with pytest.raises(exc, match=msg):
            offroad.cost_surface(*args)
    with pytest.raises(offroad.InvalidInputError, match="target 0"):
        offroad.cost_surface(t, sc.start, targets=[(0, 99)])
    with pytest.raises(offroad.InvalidParameterError, match="max_cost"):
        offroad.cost_surface(t, sc.start, max_cost=-1)
    with pytest.raises(offroad.InvalidParameterError, match="unknown plan option"):
        offroad.cost_surface(t, sc.start, no_such_option=1)
    with pytest.raises(offroad.InvalidInputError, match="negative cost"):
        offroad.cost_surface_on_costmap(-np.ones((3, 3)), (0, 0))
    with pytest.raises(offroad.InvalidInputError, match="blocked"):
        offroad.cost_surface_on_costmap(np.full((3, 3), np.inf), (0, 0))
    s = offroad.cost_surface(t, sc.start, max_cost=1.0)
    far = tuple(int(v) for v in np.argwhere(np.isinf(s.cost) & ~t.impassable)[0])
    with pytest.raises(offroad.InvalidInputError, match="not reached"):
        s.path_to(far)


def test_source_costs_continue_a_flood():
    """Seeding the cells of a region boundary with their exact costs reproduces the
    full flood inside the region (the tiles of an out-of-core search)."""
    t = _terrain(21, 14, 18, obstacle_fraction=0.1)
    rng = np.random.default_rng(21)
    (a,) = _passable(t, rng, 1)
    full = offroad.cost_surface(t, a, optimal_neighbourhood=8)
    seeds = [tuple(map(int, c)) for c in np.argwhere(np.isfinite(full.cost))]
    s = offroad.cost_surface(
        t, seeds, source_costs=[full.cost[c] for c in seeds], optimal_neighbourhood=8
    )
    np.testing.assert_array_equal(s.cost, full.cost)
    with pytest.raises(offroad.InvalidInputError, match="source costs"):
        offroad.cost_surface(t, [a], source_costs=[0.0, 1.0])
    with pytest.raises(offroad.InvalidInputError, match="source cost 0"):
        offroad.cost_surface(t, [a], source_costs=[-1.0])

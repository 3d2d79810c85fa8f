"""offroad.Router (issue #11 item 1): landmark distances equal an independent
Dijkstra (forward, and backward on the reversed graph); exact answers equal
`optimal` on random terrains (heading limits too); plan_many equals the
sequential answers; update with new obstacles stays exact; save/load round trip
and every mismatch refused; the `offroad plan --router-cache` round trip."""

from __future__ import annotations

import heapq
import json
import math
import warnings

import numpy as np
import offroad
import pytest

from tests import reference_costs as ref
from tests.helpers import random_terrain

LIMITS = {"max_pitch_up_percent": 40.0, "max_roll_percent": 45.0, "roll_penalty": 3.0}


def _terrain(seed: int, rows: int = 14, cols: int = 17, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", offroad.fit.FitWarning)
        return random_terrain(np.random.default_rng(seed), rows, cols, **kw)


def _stored_steps(w: np.ndarray) -> np.ndarray:
    """The step costs the landmark floods read (docs/planners.md "Router"):
    each rounded down to float32, then its 10 lowest mantissa bits cleared."""
    f = w.astype(np.float32)
    f = np.where(f.astype(np.float64) > w, np.nextafter(f, np.float32(0)), f)
    return (f.view(np.uint32) & np.uint32(0xFFFFFC00)).view(np.float32).astype(np.float64)


def _edge_dijkstra(terrain, root, moves, risk_weight, limits, *, reverse, stored):
    """d(root, v) (`reverse`: d(v, root)) for every v over the directed edges
    of the reference model, with the stored step costs when `stored`."""
    src, dst, w = ref.directed_edges(terrain, terrain.cell_size_m, moves, risk_weight, limits)
    if stored:
        w = _stored_steps(np.asarray(w, dtype=np.float64))
    rows, cols = terrain.shape
    out: list[list[tuple[int, float]]] = [[] for _ in range(rows * cols)]
    for a, b, j in zip(src.tolist(), dst.tolist(), np.asarray(w).tolist(), strict=True):
        if reverse:
            out[b].append((a, j))
        else:
            out[a].append((b, j))
    dist = [math.inf] * (rows * cols)
    t = root[0] * cols + root[1]
    dist[t] = 0.0
    heap = [(0.0, t)]
    while heap:
        d, v = heapq.heappop(heap)
        if d > dist[v]:
            continue
        for u, j in out[v]:
            if d + j < dist[u]:
                dist[u] = d + j
                heapq.heappush(heap, (d + j, u))
    return np.array(dist).reshape(rows, cols)


def _reverse_dijkstra(terrain, target, moves, risk_weight, limits) -> np.ndarray:
    """d(v, target) for every v: Dijkstra from `target` over the reversed edges."""
    return _edge_dijkstra(terrain, target, moves, risk_weight, limits, reverse=True, stored=False)


def _vehicle(limited: bool) -> offroad.Vehicle:
    return offroad.Vehicle(**LIMITS) if limited else offroad.Vehicle()


@pytest.mark.parametrize(
    ("seed", "moves", "limited"), [(0, 24, False), (1, 8, False), (2, 24, True)]
)
def test_landmark_distances_equal_an_independent_dijkstra(seed, moves, limited):
    t = _terrain(seed, dx=1.5, dy=1.0)
    rw = 0.5
    router = offroad.Router(
        t, landmarks=3, vehicle=_vehicle(limited), risk_weight=rw, optimal_neighbourhood=moves
    )
    assert len(router.landmarks) == 3
    limits = LIMITS if limited else None
    for i, cell in enumerate(router.landmarks):
        fwd, bwd = router.distances(i)
        assert fwd.dtype == np.float32 and fwd.shape == t.shape
        for got, reverse in ((fwd, False), (bwd, True)):
            exact = _edge_dijkstra(t, cell, moves, rw, limits, reverse=reverse, stored=False)
            stored = _edge_dijkstra(t, cell, moves, rw, limits, reverse=reverse, stored=True)
            if not reverse:
                want_f = ref.dijkstra(t, cell, t.cell_size_m, moves, rw, limits)
                assert np.allclose(exact, want_f, rtol=1e-12, atol=1e-12, equal_nan=True)
            finite = np.isfinite(exact)
            assert np.array_equal(np.isfinite(got), finite)
            assert np.array_equal(np.isfinite(stored), finite)
            g, s, w = got[finite].astype(np.float64), stored[finite], exact[finite]
            # Equal to the Dijkstra over the stored steps (distances rounded up to float32)...
            assert np.all(g >= s * (1 - 1e-12)) and np.allclose(g, s, rtol=2.4e-7, atol=1e-12)
            # ...which is never above the exact one and at most 2^-13 below it.
            assert np.all(s <= w * (1 + 1e-12)) and np.all(s >= w * (1 - 2.0**-13))
        assert fwd[cell] == 0.0 and bwd[cell] == 0.0


def _pairs(t, rng, n):
    free = np.argwhere(~t.impassable)
    idx = rng.integers(0, len(free), size=(n, 2))
    return [(tuple(map(int, free[a])), tuple(map(int, free[b]))) for a, b in idx]


def _same(router, t, vehicle, pairs, **options):
    for s, g in pairs:
        try:
            want = offroad.plan(t, s, g, "optimal", vehicle=vehicle, **options)
        except offroad.PlanningError as e:
            with pytest.raises(type(e)):
                router.plan(s, g, **options)
            continue
        got = router.plan(s, g, **options)
        assert abs(got.cost_j - want.cost_j) <= 1e-9 * max(want.cost_j, 1.0), (s, g)
        assert got.search_nodes <= want.search_nodes + 1
        assert got.planner == "optimal" and got.cells[0].tolist() == list(s)


@pytest.mark.parametrize("seed", range(6))
def test_router_equals_optimal_on_random_terrains(seed):
    t = _terrain(100 + seed, rows=12 + seed, cols=20)
    limited = seed % 2 == 1
    vehicle = _vehicle(limited)
    opts = {"risk_weight": 0.2 * seed, "optimal_neighbourhood": 24 if seed < 4 else 8}
    router = offroad.Router(t, landmarks=4, vehicle=vehicle, **opts)
    _same(router, t, vehicle, _pairs(t, np.random.default_rng(seed), 10), **opts)


def test_plan_many_equals_sequential_and_keeps_order():
    t = _terrain(7, rows=20, cols=20)
    router = offroad.Router(t, landmarks=4, threads=2)
    pairs = _pairs(t, np.random.default_rng(3), 12)
    pairs = [(s, g) for s, g in pairs if _reachable(router, s, g)]
    many = router.plan_many(pairs, threads=3)
    assert len(many) == len(pairs)
    for (s, g), r in zip(pairs, many, strict=True):
        one = router.plan(s, g)
        assert np.array_equal(one.cells, r.cells) and one.cost_j == r.cost_j


def _reachable(router, s, g) -> bool:
    try:
        router.plan(s, g)
    except offroad.PlanningError:
        return False
    return True


def test_update_with_new_obstacles_stays_exact():
    t = _terrain(11, rows=24, cols=24, obstacle_fraction=0.05)
    router = offroad.Router(t, landmarks=4)
    wall = np.zeros(t.shape, dtype=bool)
    wall[12, :] = True
    wall[12, 3] = False
    before = router.plan((2, 2), (22, 20)) if _reachable(router, (2, 2), (22, 20)) else None
    router.update(obstacles=wall)
    # The reference: a fresh optimal on the same layers with the wall impassable.
    blocked = _Layers(t, wall)
    pairs = [((2, 2), (22, 20)), ((20, 5), (1, 23)), ((0, 0), (23, 23))]
    pairs += _pairs(blocked, np.random.default_rng(5), 8)
    _same(router, blocked, offroad.Vehicle(), pairs)
    if before is not None and _reachable(router, (2, 2), (22, 20)):
        assert router.plan((2, 2), (22, 20)).cost_j >= before.cost_j
    with pytest.raises(offroad.InvalidParameterError, match="only new obstacles"):
        router.update(surface_cost=np.zeros(t.shape))
    with pytest.raises(offroad.InvalidInputError):
        router.update(obstacles=np.zeros((3, 3), dtype=bool))


class _Layers:
    """A terrain-like object: the layers of `t` with more cells impassable."""

    def __init__(self, t, wall):
        for name in ("elevation", "theta", "surface_cost", "slope_penalty", "potential"):
            setattr(self, name, getattr(t, name))
        self.impassable = t.impassable | wall
        self.cell_size_m = t.cell_size_m
        self.params = t.params
        self.dem = t.dem
        self.shape = t.shape
        self.build_time_ms = 0.0


def test_save_load_round_trip_and_mismatches(tmp_path):
    t = _terrain(21, rows=16, cols=18)
    router = offroad.Router(t, landmarks=3, risk_weight=0.3)
    path = tmp_path / "r.router"
    router.save(path)
    back = offroad.Router.load(path, t, risk_weight=0.3)
    assert back.landmarks == router.landmarks
    for i in range(3):
        for a, b in zip(router.distances(i), back.distances(i), strict=True):
            assert np.array_equal(a, b)
    for s, g in _pairs(t, np.random.default_rng(1), 6):
        if _reachable(router, s, g):
            assert back.plan(s, g).cost_j == router.plan(s, g).cost_j
    with pytest.raises(offroad.InvalidInputError, match="risk_weight"):
        offroad.Router.load(path, t, risk_weight=0.4)
    with pytest.raises(offroad.InvalidInputError, match="optimal_neighbourhood"):
        offroad.Router.load(path, t, risk_weight=0.3, optimal_neighbourhood=8)
    with pytest.raises(offroad.InvalidInputError, match="max_pitch_up_percent"):
        offroad.Router.load(path, t, risk_weight=0.3, vehicle=offroad.Vehicle(**LIMITS))
    with pytest.raises(offroad.InvalidInputError, match="16 x 18"):
        offroad.Router.load(path, _terrain(21, rows=16, cols=19), risk_weight=0.3)
    with pytest.raises(offroad.InvalidInputError, match="layers"):
        offroad.Router.load(path, _terrain(22, rows=16, cols=18), risk_weight=0.3)
    with pytest.raises(offroad.InvalidInputError, match="cells of"):
        offroad.Router.load(path, _terrain(21, rows=16, cols=18, dx=2.0), risk_weight=0.3)
    path.write_bytes(b"OFFROADR" + b"\x02\x00\x00\x00" + bytes(200))
    with pytest.raises(offroad.InvalidInputError, match="version"):
        offroad.Router.load(path, t, risk_weight=0.3)
    path.write_bytes(b"something else")
    with pytest.raises(offroad.InvalidInputError, match="magic"):
        offroad.Router.load(path, t, risk_weight=0.3)
    router.save(path)
    path.write_bytes(path.read_bytes()[:-10])
    with pytest.raises(offroad.InvalidInputError):
        offroad.Router.load(path, t, risk_weight=0.3)


def test_router_refuses_other_planners_and_graph_options():
    t = _terrain(3)
    router = offroad.Router(t, landmarks=2)
    s, g = _pairs(t, np.random.default_rng(0), 1)[0]
    with pytest.raises(offroad.InvalidParameterError, match="optimal"):
        router.plan(s, g, planner="ta-bvns")
    with pytest.raises(offroad.InvalidParameterError, match="graph options"):
        router.plan(s, g, risk_weight=1.0)
    with pytest.raises(offroad.InvalidParameterError):
        offroad.Router(t, landmarks=0)
    assert router.bytes_per_cell == 16


def test_progress_bar_only_when_asked(capsys):
    t = _terrain(4)
    offroad.Router(t, landmarks=2)
    assert capsys.readouterr().err == ""
    offroad.Router(t, landmarks=2, progress=True)
    err = capsys.readouterr().err
    assert "landmarks" in err and "2/2" in err


def test_cli_router_cache_round_trip(tmp_path, capsys):
    from offroad import cli

    cache = tmp_path / "paper-50.router"
    base = ["plan", "--scenario", "paper-50", "--no-smooth", "--json", "--router-cache", str(cache)]
    assert cli.main(base) == 0
    first = capsys.readouterr()
    assert "built and saved" in first.err and cache.exists()
    assert cli.main(base) == 0
    second = capsys.readouterr()
    assert "loaded" in second.err
    assert (
        cli.main(
            ["plan", "--scenario", "paper-50", "--no-smooth", "--json", "--planner", "optimal"]
        )
        == 0
    )
    plain = capsys.readouterr()
    j = [json.loads(out.out)["metrics"]["cost_j"] for out in (first, second, plain)]
    assert j[0] == j[1] and abs(j[0] - j[2]) <= 1e-9 * j[2]
    # Other graph options: the cache does not match, it is rebuilt.
    assert cli.main([*base, "--risk-weight", "0.5"]) == 0
    assert "does not match" in capsys.readouterr().err
    # A router answers optimal only.
    assert cli.main([*base, "--planner", "ta-bvns"]) == 2


def test_bounded_on_a_router_proves_its_gap():
    t = _terrain(41, rows=30, cols=30, obstacle_fraction=0.1)
    router = offroad.Router(t, landmarks=4)
    for s, g in _pairs(t, np.random.default_rng(2), 8):
        if not _reachable(router, s, g):
            continue
        exact = router.plan(s, g)
        assert exact.gap_bound == 0.0 and exact.lower_bound == exact.cost_j
        for eps in (0.0, 0.05, 0.5):
            r = router.plan(s, g, planner="bounded", suboptimality=eps)
            assert r.planner == "bounded"
            assert r.cost_j <= (1 + eps) * exact.cost_j * (1 + 1e-12)
            assert r.lower_bound <= exact.cost_j * (1 + 1e-12)
            assert r.gap_bound <= eps + 1e-9


def _connected_far_pair(terrain, router, rng) -> tuple[tuple[int, int], tuple[int, int]]:
    """Two passable cells at least half the diagonal apart that the first landmark's
    floods reach (so a path exists both ways)."""
    fwd, bwd = router.distances(0)
    free = np.argwhere(~terrain.impassable & np.isfinite(fwd) & np.isfinite(bwd))
    rows, cols = terrain.shape
    while True:
        a, b = free[rng.integers(0, len(free), 2)]
        if np.hypot(*(a - b)) >= 0.5 * np.hypot(rows, cols):
            return (int(a[0]), int(a[1])), (int(b[0]), int(b[1]))


def test_two_thread_searches_on_a_large_map_are_exact_bounded_and_repeatable() -> None:
    """At 2^18 cells and more the default `optimal`, `bounded` and Router queries
    search from both ends on two threads (lockstep phases): each `optimal` J equals
    the one-thread search's to 1e-9, `bounded` stays within its suboptimality of it
    with a lower bound that is one, and a second run gives the very same path and
    node counts."""
    terrain = _terrain(11, 512, 512, obstacle_fraction=0.1)
    router = offroad.Router(terrain, landmarks=4)
    rng = np.random.default_rng(5)
    for _ in range(3):
        s, g = _connected_far_pair(terrain, router, rng)
        one = offroad.plan(terrain, s, g, "optimal", parallel=False)
        assert one.backward_nodes == 0
        answers = {
            "optimal": offroad.plan(terrain, s, g, "optimal"),
            "router": router.plan(s, g),
            "router-one-thread": router.plan(s, g, parallel=False),
        }
        for name, r in answers.items():
            assert r.cost_j == pytest.approx(one.cost_j, rel=1e-9), name
            assert r.gap_bound == 0.0, name
        assert answers["optimal"].backward_nodes > 0 and answers["router"].backward_nodes > 0
        for eps in (0.05, 0.3):
            b = offroad.plan(terrain, s, g, "bounded", suboptimality=eps)
            rb = router.plan(s, g, planner="bounded", suboptimality=eps)
            for r in (b, rb):
                assert r.cost_j <= (1 + eps) * one.cost_j * (1 + 1e-12)
                assert r.lower_bound <= one.cost_j * (1 + 1e-12)
                assert r.gap_bound <= eps + 1e-12
        repeat = {
            "router": lambda: router.plan(s, g),  # noqa: B023 (called in this iteration)
            "bounded": lambda: offroad.plan(terrain, s, g, "bounded"),  # noqa: B023
        }
        for name, run in repeat.items():
            first, again = run(), run()
            np.testing.assert_array_equal(again.cells, first.cells, err_msg=name)
            assert (again.forward_nodes, again.backward_nodes, again.cost_j) == (
                first.forward_nodes,
                first.backward_nodes,
                first.cost_j,
            ), name

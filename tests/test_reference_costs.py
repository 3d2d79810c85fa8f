"""Tests of the reference cost model itself (tests/reference_costs.py), on inputs whose
answers are worked out by hand, so that the references can be trusted when the core is
compared against them."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from tests import reference_costs as ref

SQRT5 = math.sqrt(5.0)
SQRT2 = math.sqrt(2.0)


def random_layers(rng: np.random.Generator, rows: int, cols: int, obstacles: float = 0.0):
    """Random layers with every term of the cost model switched on."""
    return ref.Layers(
        elevation=rng.random((rows, cols)) * 3.0,
        surface_cost=0.5 + rng.random((rows, cols)) * 4.0,
        theta=rng.random((rows, cols)) * 0.6,
        slope_penalty=rng.random((rows, cols)) * 5.0,
        potential=rng.random((rows, cols)),
        impassable=rng.random((rows, cols)) < obstacles,
    )


def close(a, b, rel=1e-12):
    return all(x == pytest.approx(y, rel=rel, abs=rel) for x, y in zip(a, b, strict=True))


# --- crossed cells --------------------------------------------------------------------------


def test_unit_move_is_the_papers_d4_on_non_square_cells():
    dx, dy = 2.0, 3.0
    lay = ref.Layers(
        elevation=[[1.0, 1.5]],
        surface_cost=[[3.0, 5.0]],
        theta=[[0.1, 0.3]],
        slope_penalty=[[7.0, 11.0]],
        potential=[[0.2, 0.4]],
    )
    a, b = ref.cell_centre((0, 0), (dx, dy)), ref.cell_centre((0, 1), (dx, dy))
    assert a == (1.0, 1.5) and b == (3.0, 1.5)
    assert ref.crossed_cells(a, b, (1, 2), (dx, dy)) == [((0, 0), 1.0), ((0, 1), 1.0)]
    # East, uphill by 0.5 m over d = dx = 2 m: w(b)·d + k0(b)·ΔH, risk P(b)·d.
    terrain, risk, j = ref.move_cost(lay, (0, 0), (0, 1), (dx, dy), risk_weight=2.0)
    assert terrain == pytest.approx(5.0 * 2.0 / math.cos(0.3) + 11.0 * 0.5, rel=1e-14)
    assert risk == pytest.approx(0.4 * 2.0, rel=1e-14)
    assert j == pytest.approx(terrain + 2.0 * risk, rel=1e-14)
    # West, downhill: no climb, the rates of the west cell.
    terrain, risk, _ = ref.move_cost(lay, (0, 1), (0, 0), (dx, dy))
    assert terrain == pytest.approx(3.0 * 2.0 / math.cos(0.1), rel=1e-14)
    assert risk == pytest.approx(0.2 * 2.0, rel=1e-14)
    # The same map on its side (2 × 1): the move runs along a column, d = dy = 3 m.
    side = ref.Layers(**{k: np.asarray(getattr(lay, k)).T for k in ref.LAYER_FIELDS})
    terrain, risk, _ = ref.move_cost(side, (0, 0), (1, 0), (dx, dy))
    assert terrain == pytest.approx(5.0 * 3.0 / math.cos(0.3) + 11.0 * 0.5, rel=1e-14)
    assert risk == pytest.approx(0.4 * 3.0, rel=1e-14)
    # Level ground: sec(0) is exactly 1.
    flat = ref.Layers(elevation=np.zeros((1, 2)), surface_cost=[[1.0, 2.5]])
    assert ref.move_cost(flat, (0, 0), (0, 1), (dx, dy)) == (5.0, 0.0, 5.0)


@pytest.mark.parametrize("cell", [(1.0, 1.0), (1.3, 0.7)])
def test_a_straight_two_cell_move_costs_the_two_unit_moves(cell):
    rng = np.random.default_rng(1)
    lay = random_layers(rng, 6, 7)
    limits = ref.HeadingLimits(roll_penalty=0.7)
    checked = 0
    for a in itertools.product(range(6), range(7)):
        for dr, dc in ref.MOVES_8:
            mid, b = (a[0] + dr, a[1] + dc), (a[0] + 2 * dr, a[1] + 2 * dc)
            if not (0 <= b[0] < 6 and 0 <= b[1] < 7):
                continue
            long = ref.move_cost(lay, a, b, cell, risk_weight=1.7, limits=limits)
            first = ref.move_cost(lay, a, mid, cell, risk_weight=1.7, limits=limits)
            second = ref.move_cost(lay, mid, b, cell, risk_weight=1.7, limits=limits)
            assert close(long, [x + y for x, y in zip(first, second, strict=True)]), (a, b)
            checked += 1
    assert checked > 100


def test_knight_move_crosses_four_quarters():
    # The segment from the centre of (0, 0) to that of (2, 1) on 1 m cells, in (x, y) =
    # (col, row): x = 0.5 + t, y = 0.5 + 2t for t in [0, 1], length √5. It meets the row line
    # y = 1 at t = 1/4 (x = 0.75, inside column 0), the column line x = 1 at t = 1/2 (y = 1.5,
    # the middle of the edge between (1, 0) and (1, 1), not a corner) and the row line y = 2 at
    # t = 3/4 (x = 1.25). So it crosses (0, 0), (1, 0), (1, 1), (2, 1), a quarter of √5 in each.
    crossed = ref.crossed_cells((0.5, 0.5), (1.5, 2.5), (3, 2), 1.0)
    assert [c for c, _ in crossed] == [(0, 0), (1, 0), (1, 1), (2, 1)]
    for _, length in crossed:
        assert length == pytest.approx(SQRT5 / 4, rel=1e-14)
    # No corner is touched: the supercover is the crossed cells.
    assert ref.supercover((0.5, 0.5), (1.5, 2.5), (3, 2), 1.0) == [(0, 0), (1, 0), (1, 1), (2, 1)]
    # Its cost: start and end quarters at w(2, 1), the middle ones at their own rates, climbs
    # 0 → 1 (k0 = 1), 1 → 0.5 (none), 0.5 → 2 (k0 = 3).
    lay = ref.Layers(
        elevation=[[0.0, 9.0], [1.0, 0.5], [9.0, 2.0]],
        surface_cost=[[10.0, 100.0], [2.0, 3.0], [100.0, 4.0]],
        slope_penalty=[[0.0, 0.0], [1.0, 0.0], [0.0, 3.0]],
        potential=[[5.0, 50.0], [0.25, 0.5], [50.0, 1.0]],
    )
    terrain, risk, j = ref.move_cost(lay, (0, 0), (2, 1), 1.0, risk_weight=0.5)
    q = SQRT5 / 4
    assert terrain == pytest.approx(
        2 * q * 4.0 + q * 2.0 + q * 3.0 + 1.0 * 1.0 + 3.0 * 1.5, rel=1e-14
    )
    assert risk == pytest.approx(2 * q * 1.0 + q * 0.25 + q * 0.5, rel=1e-14)
    assert j == pytest.approx(terrain + 0.5 * risk, rel=1e-14)
    # The transposed move (1, 2) crosses the transposed cells; a wall at (0, 1) does not block
    # the (2, 1) move, a wall at (1, 0) does.
    assert [c for c, _ in ref.crossed_cells((0.5, 0.5), (2.5, 1.5), (2, 3), 1.0)] == [
        (0, 0),
        (0, 1),
        (1, 1),
        (1, 2),
    ]
    wall = np.zeros((3, 2), dtype=bool)
    wall[0, 1] = True
    assert ref.move_allowed(ref.Layers(np.zeros((3, 2)), impassable=wall), (0, 0), (2, 1))
    wall[0, 1], wall[1, 0] = False, True
    assert not ref.move_allowed(ref.Layers(np.zeros((3, 2)), impassable=wall), (0, 0), (2, 1))


@pytest.mark.parametrize("cell", [(1.0, 1.0), (0.3, 0.1)])
def test_a_2_2_move_crosses_only_the_diagonal(cell):
    dx, dy = cell
    p, q = ref.cell_centre((0, 0), cell), ref.cell_centre((2, 2), cell)
    crossed = ref.crossed_cells(p, q, (3, 3), cell)
    h = math.hypot(dx, dy)
    assert [c for c, _ in crossed] == [(0, 0), (1, 1), (2, 2)]
    assert [length for _, length in crossed] == pytest.approx([h / 2, h, h / 2], rel=1e-12)
    if cell == (1.0, 1.0):
        assert h / 2 == pytest.approx(SQRT2 / 2)
    # The corner-touched cells are in the supercover and block the move.
    touched = [(0, 1), (1, 0), (1, 2), (2, 1)]
    assert ref.supercover(p, q, (3, 3), cell) == sorted([(0, 0), (1, 1), (2, 2), *touched])
    free = ref.Layers(np.zeros((3, 3)))
    assert ref.move_allowed(free, (0, 0), (2, 2)) and ref.move_allowed(free, (2, 2), (0, 0))
    for t in [*touched, (0, 0), (1, 1), (2, 2)]:
        wall = np.zeros((3, 3), dtype=bool)
        wall[t] = True
        assert not ref.move_allowed(ref.Layers(np.zeros((3, 3)), impassable=wall), (0, 0), (2, 2))
    wall = np.ones((3, 3), dtype=bool)  # walls at the far corners (0, 2), (2, 0) only
    for t in [*touched, (0, 0), (1, 1), (2, 2)]:
        wall[t] = False
    assert ref.move_allowed(ref.Layers(np.zeros((3, 3)), impassable=wall), (0, 0), (2, 2))


def test_a_diagonal_unit_move_needs_both_orthogonal_neighbours():
    for blocked in [(0, 1), (1, 0)]:
        wall = np.zeros((2, 2), dtype=bool)
        wall[blocked] = True
        lay = ref.Layers(np.zeros((2, 2)), impassable=wall)
        assert not ref.move_allowed(lay, (0, 0), (1, 1))
        assert not ref.move_allowed(lay, (1, 1), (0, 0))
        open_neighbour = (1, 0) if blocked == (0, 1) else (0, 1)
        assert ref.move_allowed(lay, (0, 0), open_neighbour)
    # The corner touch costs nothing: only the two diagonal cells are crossed.
    crossed = ref.crossed_cells((0.5, 0.5), (1.5, 1.5), (2, 2), 1.0)
    assert [c for c, _ in crossed] == [(0, 0), (1, 1)]
    # Also through a corner at a shallow angle, off the cell centres.
    crossed = ref.crossed_cells((0.2, 0.6), (1.8, 1.4), (2, 2), 1.0)
    assert [c for c, _ in crossed] == [(0, 0), (1, 1)]
    assert [length for _, length in crossed] == pytest.approx([math.hypot(0.8, 0.4)] * 2)


def test_a_segment_along_a_cell_boundary_is_split_half_and_half():
    # Down the line x = 1 between columns 0 and 1, from y = 0.5 to y = 2.5: 0.5 m in row 0,
    # 1 m in row 1, 0.5 m in row 2, each shared by the cells on both sides.
    crossed = ref.crossed_cells((1.0, 0.5), (1.0, 2.5), (3, 3), 1.0)
    assert crossed == [
        ((0, 0), 0.25),
        ((0, 1), 0.25),
        ((1, 0), 0.5),
        ((1, 1), 0.5),
        ((2, 0), 0.25),
        ((2, 1), 0.25),
    ]
    # Along the row line y = 2 (dy = 0.5 m) between rows 3 and 4, westwards from x = 5 to
    # x = 1 on 2 m columns: 1 m in column 2, 2 m in column 1, 1 m in column 0.
    crossed = ref.crossed_cells((5.0, 2.0), (1.0, 2.0), (6, 3), (2.0, 0.5))
    assert crossed == [
        ((3, 2), 0.5),
        ((4, 2), 0.5),
        ((3, 1), 1.0),
        ((4, 1), 1.0),
        ((3, 0), 0.5),
        ((4, 0), 0.5),
    ]
    # On the map's edge the in-map cell gets all of it (west edge and south edge).
    assert ref.crossed_cells((0.0, 0.5), (0.0, 2.5), (3, 3), 1.0) == [
        ((0, 0), 0.5),
        ((1, 0), 1.0),
        ((2, 0), 0.5),
    ]
    assert ref.crossed_cells((0.5, 3.0), (1.5, 3.0), (3, 3), 1.0) == [((2, 0), 0.5), ((2, 1), 0.5)]
    # Nothing is lost: the lengths add up to the segment.
    total = sum(length for _, length in ref.crossed_cells((1.0, 0.2), (1.0, 2.9), (3, 3), 1.0))
    assert total == pytest.approx(2.7, rel=1e-14)


def test_a_segment_along_a_boundary_costs_the_mean_of_its_two_sides():
    rng = np.random.default_rng(7)
    cell = (1.5, 0.8)
    lay = random_layers(rng, 5, 5)
    limits = ref.HeadingLimits(roll_penalty=0.9)
    # Two collinear segments down the line x = 2·dx (one run), then back up part of it.
    pts = np.array([[2 * 1.5, 0.3], [2 * 1.5, 1.7], [2 * 1.5, 3.9], [2 * 1.5, 2.1]])
    eps = np.array([1e-9, 0.0])
    on_line = ref.polyline_cost(lay, pts, cell, risk_weight=1.3, limits=limits)
    west = ref.polyline_cost(lay, pts - eps, cell, risk_weight=1.3, limits=limits)
    east = ref.polyline_cost(lay, pts + eps, cell, risk_weight=1.3, limits=limits)
    assert close(on_line, [(w + e) / 2 for w, e in zip(west, east, strict=True)], rel=1e-7)
    assert not close(west, east, rel=1e-3)  # the two sides do differ
    # The same along a row line, eastwards.
    pts = np.array([[0.2, 3 * 0.8], [6.1, 3 * 0.8]])
    eps = np.array([0.0, 1e-9])
    on_line = ref.polyline_cost(lay, pts, cell, limits=limits)
    north = ref.polyline_cost(lay, pts - eps, cell, limits=limits)
    south = ref.polyline_cost(lay, pts + eps, cell, limits=limits)
    assert close(on_line, [(n + s) / 2 for n, s in zip(north, south, strict=True)], rel=1e-7)


def test_climb_onto_and_off_a_boundary_run_by_hand():
    # From the centre of (0, 0) east to the line x = 1, down it to y = 2.5, east to the centre
    # of (2, 1). The run along x = 1 is the west strand (0,0),(1,0),(2,0) or the east strand
    # (0,1),(1,1),(2,1), half each; the climb is the mean of the two strands' climbs.
    z = np.array([[0.0, 1.0], [2.0, 4.0], [3.0, 8.0]])
    k0 = np.array([[1.0, 10.0], [100.0, 1000.0], [1e4, 1e5]])
    lay = ref.Layers(elevation=z, slope_penalty=k0)
    pts = [(0.5, 0.5), (1.0, 0.5), (1.0, 2.5), (1.5, 2.5)]
    terrain, _, _ = ref.polyline_cost(lay, pts, 1.0)
    west = 100.0 * 2.0 + 1e4 * 1.0 + 1e5 * 5.0  # (0,0)→(1,0)→(2,0)→(2,1)
    east = 10.0 * 1.0 + 1000.0 * 3.0 + 1e5 * 4.0  # (0,0)→(0,1)→(1,1)→(2,1)
    length = 0.5 + 2.0 + 0.5  # w = 1 everywhere
    assert terrain == pytest.approx(length + (west + east) / 2, rel=1e-14)


def test_polyline_through_cell_centres_costs_its_grid_moves():
    rng = np.random.default_rng(3)
    cell = (1.1, 0.6)
    lay = random_layers(rng, 12, 12)
    limits = {"roll_penalty": 0.4}
    for _ in range(5):
        path = [(6, 6)]
        while len(path) < 15:
            dr, dc = ref.MOVES_24[rng.integers(len(ref.MOVES_24))]
            nxt = (path[-1][0] + dr, path[-1][1] + dc)
            if 0 <= nxt[0] < 12 and 0 <= nxt[1] < 12:
                path.append(nxt)
        pts = [ref.cell_centre(c, cell) for c in path]
        moves = [ref.move_cost(lay, a, b, cell, 0.8, limits) for a, b in itertools.pairwise(path)]
        summed = [sum(m[i] for m in moves) for i in range(3)]
        assert close(ref.polyline_cost(lay, pts, cell, 0.8, limits), summed)
        assert close(ref.path_cost(lay, path, cell, 0.8, limits), summed)


def test_polyline_rules_by_hand():
    lay = ref.Layers(
        elevation=[[0.0, 1.0]],
        surface_cost=[[2.0, 3.0]],
        slope_penalty=[[5.0, 7.0]],
        potential=[[0.5, 0.25]],
    )
    # From x = 0.2 to x = 1.6 on 1 m cells: the 0.8 m in the start cell at the end cell's
    # rate, 0.6 m in the end cell, one climb of 1 m at k0 = 7.
    terrain, risk, _ = ref.polyline_cost(lay, [(0.2, 0.5), (1.6, 0.5)], 1.0)
    assert terrain == pytest.approx(1.4 * 3.0 + 7.0, rel=1e-14)
    assert risk == pytest.approx(1.4 * 0.25, rel=1e-14)
    # Split at x = 0.9: the first segment stays in (0, 0) and pays its own rate.
    terrain, _, _ = ref.polyline_cost(lay, [(0.2, 0.5), (0.9, 0.5), (1.6, 0.5)], 1.0)
    assert terrain == pytest.approx(0.7 * 2.0 + 0.7 * 3.0 + 7.0, rel=1e-14)
    # A repeated point is a zero-length segment; back and forth climbs each time it rises.
    terrain, _, _ = ref.polyline_cost(
        lay, [(0.5, 0.5), (0.5, 0.5), (1.5, 0.5), (0.5, 0.5), (1.5, 0.5)], 1.0
    )
    assert terrain == pytest.approx(3.0 + 2.0 + 3.0 + 2 * 7.0, rel=1e-14)


def test_degenerate_and_off_map_segments():
    assert ref.crossed_cells((0.5, 0.5), (0.5, 0.5), (2, 2), 1.0) == []
    with pytest.raises(ref.OffMapError):
        ref.crossed_cells((0.5, 0.5), (2.5, 0.5), (2, 2), 1.0)
    with pytest.raises(ref.OffMapError):
        ref.crossed_cells((-0.5, 0.5), (-0.5, 1.5), (2, 2), 1.0)
    lay = ref.Layers(np.zeros((2, 2)))
    assert not ref.polyline_allowed(lay, [(0.5, 0.5), (2.5, 0.5)], 1.0)
    assert ref.polyline_allowed(lay, [(0.5, 0.5), (2.0, 0.5)], 1.0)  # ends on the east edge
    assert not ref.move_allowed(lay, (0, 0), (0, 2))
    # Exact intersections on awkward cell sizes: a 7-cell diagonal on 0.3 × 0.1 m cells.
    cell = (0.3, 0.1)
    crossed = ref.crossed_cells(
        ref.cell_centre((0, 0), cell), ref.cell_centre((6, 6), cell), (7, 7), cell
    )
    assert [c for c, _ in crossed] == [(i, i) for i in range(7)]


# --- the search -----------------------------------------------------------------------------


@pytest.mark.parametrize("cell", [(1.0, 1.0), (1.7, 0.6)])
def test_eight_move_dijkstra_on_flat_unit_cost_is_octile_distance(cell):
    dx, dy = cell
    lay = ref.Layers(np.zeros((9, 11)))
    start = (3, 4)
    dist = ref.dijkstra(lay, start, cell, moves=8)
    for r, c in itertools.product(range(9), range(11)):
        nr, nc = abs(r - start[0]), abs(c - start[1])
        m = min(nr, nc)
        octile = m * math.hypot(dx, dy) + (nr - m) * dy + (nc - m) * dx
        assert dist[r, c] == pytest.approx(octile, rel=1e-12, abs=1e-12)
    # The 24 moves reach a knight's cell along the straight segment.
    dist24 = ref.dijkstra(lay, start, cell, moves=24)
    assert dist24[start[0] + 2, start[1] + 1] == pytest.approx(math.hypot(dx, 2 * dy), rel=1e-12)
    assert dist24[start[0] + 2, start[1] + 1] < dist[start[0] + 2, start[1] + 1] - 0.1


def _random_terrains():
    rng = np.random.default_rng(11)
    for _ in range(3):
        lay = random_layers(rng, 11, 13, obstacles=0.2)
        lay.impassable[5, 6] = False
        yield lay, (1.0, 1.0), 1.0
    lay = random_layers(rng, 10, 9, obstacles=0.15)
    lay.impassable[5, 6] = False
    yield lay, (2.0, 0.7), 0.0
    from tests.helpers import random_terrain

    for k in range(2):
        terrain = random_terrain(np.random.default_rng(20 + k), 12, 10, dx=1.5, dy=1.0)
        lay = ref.Layers.from_terrain(terrain)
        lay.impassable = lay.impassable.copy()
        lay.impassable[5, 6] = False
        yield lay, terrain.cell_size_m, 2.0


def test_24_move_optimum_is_never_above_the_8_move_one_and_paths_pay_their_distance():
    strictly_lower = 0
    for lay, cell, rw in _random_terrains():
        start = (5, 6)
        d8, p8 = ref.dijkstra(lay, start, cell, moves=8, risk_weight=rw, return_predecessors=True)
        d24, p24 = ref.dijkstra(
            lay, start, cell, moves=24, risk_weight=rw, return_predecessors=True
        )
        assert np.all(np.isfinite(d24) | ~np.isfinite(d8))
        reach = np.isfinite(d8)
        assert reach.sum() > 10
        assert np.all(d24[reach] <= d8[reach] * (1 + 1e-12))
        strictly_lower += int(np.sum(d24[reach] < d8[reach] * (1 - 1e-9)))
        # Every optimal path is made of allowed moves and pays exactly its distance.
        for dist, pred in ((d8, p8), (d24, p24)):
            for goal in zip(*np.nonzero(np.isfinite(dist)), strict=True):
                path = ref.path_from_predecessors(pred, start, goal)
                assert path is not None and path[0] == start
                assert all(ref.move_allowed(lay, a, b) for a, b in itertools.pairwise(path))
                j = ref.path_cost(lay, path, cell, risk_weight=rw)[2]
                assert j == pytest.approx(dist[goal], rel=1e-9, abs=1e-12)
        unreachable = (
            tuple(np.argwhere(~np.isfinite(d24))[0]) if (~np.isfinite(d24)).any() else None
        )
        if unreachable is not None:
            assert ref.path_from_predecessors(p24, start, unreachable) is None
    assert strictly_lower > 20


def test_directed_edges_agree_with_move_cost_and_move_allowed():
    rng = np.random.default_rng(5)
    rows, cols, cell = 6, 7, (1.2, 0.9)
    lay = random_layers(rng, rows, cols, obstacles=0.15)
    lay.elevation = lay.elevation * 0.6
    limits = ref.HeadingLimits(
        max_pitch_up_percent=30.0,
        max_pitch_down_percent=45.0,
        max_roll_percent=25.0,
        roll_penalty=0.3,
    )
    src, dst, j = ref.directed_edges(lay, cell, 24, risk_weight=0.7, limits=limits)
    edges = {(int(s), int(d)): float(w) for s, d, w in zip(src, dst, j, strict=True)}
    assert len(edges) == len(src)
    allowed = rejected_by_limits = 0
    for a in itertools.product(range(rows), range(cols)):
        for dr, dc in ref.MOVES_24:
            b = (a[0] + dr, a[1] + dc)
            key = (a[0] * cols + a[1], b[0] * cols + b[1])
            ok = ref.move_allowed(lay, a, b, limits, cell)
            assert (key in edges) == ok, (a, b)
            if ok:
                allowed += 1
                assert edges[key] == pytest.approx(
                    ref.move_cost(lay, a, b, cell, 0.7, limits)[2], rel=1e-12
                )
            elif ref.move_allowed(lay, a, b):
                rejected_by_limits += 1
    assert allowed > 100 and rejected_by_limits > 20


# --- heading limits -------------------------------------------------------------------------


def test_gradient_by_hand_and_against_the_terrain_slope():
    dx, dy = 2.0, 0.5
    rows, cols = 5, 6
    y = (np.arange(rows)[:, None] + 0.5) * dy
    x = (np.arange(cols)[None, :] + 0.5) * dx
    z = 0.25 * x - 0.4 * y + 3.0  # rises 0.25 m/m east and 0.4 m/m north
    gx, gy = ref.gradient(z, (dx, dy))
    assert gx[1:-1, 1:-1] == pytest.approx(np.full((3, 4), 0.25), rel=1e-12)
    assert gy[1:-1, 1:-1] == pytest.approx(np.full((3, 4), -0.4), rel=1e-12)
    # The replicated border halves the difference across it.
    assert gy[0, 2] == pytest.approx(-0.2, rel=1e-12) and gx[2, -1] == pytest.approx(
        0.125, rel=1e-12
    )
    # A NaN neighbour is replaced by the centre value; a NaN centre gives NaN.
    zn = z.copy()
    zn[2, 3] = np.nan
    gxn, gyn = ref.gradient(zn, (dx, dy))
    assert np.isnan(gxn[2, 3]) and np.isnan(gyn[2, 3])
    window = z[1:4, 1:4].copy()
    window[1, 2] = window[1, 1]
    assert gxn[2, 2] == pytest.approx(
        (window[:, 2].sum() - window[:, 0].sum()) / (6 * dx), rel=1e-12
    )
    # The slope is the paper's D2 the core computes.
    import offroad

    rng = np.random.default_rng(2)
    dem = rng.random((7, 8)) * 5.0
    terrain = offroad.Terrain(offroad.Dem(dem, cell_size_m=(dx, dy)))
    gx, gy = ref.gradient(dem, (dx, dy))
    assert 100.0 * np.hypot(gx, gy) == pytest.approx(terrain.slope_percent, rel=1e-12, abs=1e-12)


def ramp(rows: int = 9, cols: int = 9, cell=(1.0, 1.0), grade: float = 0.3):
    """A planar ramp rising northwards at `grade`, its border rows impassable (the
    replicated border halves the gradient there)."""
    _, dy = cell
    z = grade * dy * (rows - 1 - np.arange(rows, dtype=float))[:, None] * np.ones((1, cols))
    wall = np.zeros((rows, cols), dtype=bool)
    wall[0, :] = wall[-1, :] = True
    return ref.Layers(
        elevation=z,
        theta=np.full((rows, cols), math.atan(grade)),
        impassable=wall,
        cell_size_m=cell,
    )


@pytest.mark.parametrize("cell", [(1.0, 1.0), (2.0, 0.5)])
def test_on_a_30_percent_ramp_up_and_down_are_allowed_across_is_not(cell):
    lay = ramp(cell=cell)
    roll20 = ref.HeadingLimits(max_roll_percent=20.0)
    a = (4, 4)
    gx, gy = ref.gradient(lay.elevation, cell)
    assert (gx[a], gy[a]) == pytest.approx((0.0, -0.3), abs=1e-12)
    for b, ok in [((3, 4), True), ((5, 4), True), ((4, 5), False), ((4, 3), False), ((3, 5), None)]:
        assert ref.move_allowed(lay, a, b)  # all allowed without limits
        if ok is not None:
            assert ref.move_allowed(lay, a, b, roll20) is ok, b
    # Pitch and roll of the moves by hand: north is 30 % up, south 30 % down, east all roll.
    for b, (pitch, roll) in [((3, 4), (30.0, 0.0)), ((5, 4), (-30.0, 0.0)), ((4, 5), (0.0, 30.0))]:
        u = ref.move_heading(a, b, cell)
        assert ref.pitch_roll(gx[a], gy[a], u) == pytest.approx((pitch, roll), abs=1e-9)
    # The pitch limits are directed: 25 % up forbids north, allows south; 25 % down the reverse.
    up25 = ref.HeadingLimits(max_pitch_up_percent=25.0)
    down25 = {"max_pitch_down_percent": 25.0}
    assert not ref.move_allowed(lay, a, (3, 4), up25) and ref.move_allowed(lay, a, (5, 4), up25)
    assert ref.move_allowed(lay, a, (3, 4), down25) and not ref.move_allowed(lay, a, (5, 4), down25)
    assert ref.move_allowed(lay, a, (4, 5), up25) and ref.move_allowed(lay, a, (4, 5), down25)
    if cell == (1.0, 1.0):
        # A diagonal rolls 30/√2 ≈ 21.2 %, a steep knight (2, 1) 30/√5 ≈ 13.4 %, (1, 2) 26.8 %.
        assert not ref.move_allowed(lay, a, (3, 5), roll20)
        assert ref.move_allowed(lay, a, (2, 5), roll20) and ref.move_allowed(lay, a, (6, 3), roll20)
        assert not ref.move_allowed(lay, a, (3, 6), roll20)
        assert ref.polyline_extremes(lay, [(4.5, 4.5), (5.5, 2.5)], cell) == pytest.approx(
            {
                "max_pitch_up_percent": 60 / SQRT5,
                "max_pitch_down_percent": 0.0,
                "max_roll_percent": 30 / SQRT5,
            }
        )
    # The polyline checks read the same limits.
    ca, cn, ce = (ref.cell_centre(c, cell) for c in (a, (2, 4), (4, 6)))
    assert ref.polyline_allowed(lay, [ca, cn], cell, roll20)
    assert not ref.polyline_allowed(lay, [ca, ce], cell, roll20)
    assert ref.polyline_allowed(lay, [ca, ce], cell)


def test_on_the_ramp_a_goal_reachable_only_by_traversing_is_unreachable():
    lay = ramp()
    start, goal = (4, 1), (4, 7)
    assert np.isfinite(ref.dijkstra(lay, start, 1.0, moves=8)[goal])
    roll20 = ref.HeadingLimits(max_roll_percent=20.0)
    dist = ref.dijkstra(lay, start, 1.0, moves=8, limits=roll20)
    # With 8 moves only the start's column is reachable: every sideways move rolls ≥ 21 %.
    reach = np.isfinite(dist)
    assert reach[1:-1, 1].all() and reach.sum() == 7 and not reach[goal]
    # The 24 moves zigzag there with steep knight moves (13.4 % roll), and no further when the
    # roll limit is below that.
    assert np.isfinite(ref.dijkstra(lay, start, 1.0, moves=24, limits=roll20)[goal])
    assert not np.isfinite(
        ref.dijkstra(lay, start, 1.0, moves=24, limits={"max_roll_percent": 10.0})[goal]
    )


def test_roll_penalty_by_hand():
    lay = ramp()
    sec = 1.0 / math.cos(math.atan(0.3))
    limits = ref.HeadingLimits(roll_penalty=2.0)
    # Across the ramp: roll 30 % on both cells, 2·0.3² extra per metre.
    assert ref.move_cost(lay, (4, 4), (4, 5), 1.0, limits=limits)[0] == pytest.approx(
        sec + 2.0 * 0.09, rel=1e-12
    )
    # Straight up: no roll, no penalty.
    assert ref.move_cost(lay, (4, 4), (3, 4), 1.0, limits=limits)[0] == pytest.approx(
        sec, rel=1e-12
    )
    # Diagonal: roll 30/√2 %, length √2.
    assert ref.move_cost(lay, (4, 4), (3, 5), 1.0, limits=limits)[0] == pytest.approx(
        SQRT2 * (sec + 2.0 * 0.045), rel=1e-12
    )


MIRRORS = {
    "left-right": (np.fliplr, lambda c, shape: (c[0], shape[1] - 1 - c[1])),
    "up-down": (np.flipud, lambda c, shape: (shape[0] - 1 - c[0], c[1])),
    "half-turn": (
        lambda a: np.rot90(a, 2),
        lambda c, shape: (shape[0] - 1 - c[0], shape[1] - 1 - c[1]),
    ),
}


@pytest.mark.parametrize("mirror", sorted(MIRRORS))
@pytest.mark.parametrize("setting", ["equal limits, no climb term", "unequal limits, climb term"])
def test_a_to_b_equals_b_to_a_on_mirrored_inputs(mirror, setting):
    flip, image = MIRRORS[mirror]
    rng = np.random.default_rng(17)
    rows, cols, cell = 9, 10, (1.2, 0.8)
    lay = random_layers(rng, rows, cols, obstacles=0.1)
    lay.elevation = lay.elevation * 0.5
    if setting.startswith("equal"):
        lay.slope_penalty = np.zeros((rows, cols))
        limits = ref.HeadingLimits(35.0, 35.0, 30.0, roll_penalty=0.5)
    else:
        limits = ref.HeadingLimits(30.0, 50.0, 30.0, roll_penalty=0.5)
    mirrored = ref.Layers(**{k: flip(getattr(lay, k)).copy() for k in ref.LAYER_FIELDS})
    a = (2, 3)
    b = image(a, (rows, cols))
    lay.impassable[a] = lay.impassable[b] = mirrored.impassable[a] = mirrored.impassable[b] = False
    forward = ref.dijkstra(lay, a, cell, 24, risk_weight=0.8, limits=limits)
    backward = ref.dijkstra(mirrored, b, cell, 24, risk_weight=0.8, limits=limits)
    # J of A → B on the terrain equals J of B → A on its mirror image (where B stands where A
    # stood), and the same for every other goal.
    assert np.isfinite(forward[b]) and backward[a] == pytest.approx(forward[b], rel=1e-9)
    assert np.array_equal(np.isfinite(flip(forward)), np.isfinite(backward))
    finite = np.isfinite(backward)
    assert flip(forward)[finite] == pytest.approx(backward[finite], rel=1e-9)
    assert finite.sum() > 40
    # The limits do cut edges here, so the directed checks are exercised.
    assert np.sum(np.isfinite(ref.dijkstra(lay, a, cell, 24, 0.8))) >= finite.sum()
    assert len(ref.directed_edges(lay, cell, 24, limits=limits)[0]) < len(
        ref.directed_edges(lay, cell, 24)[0]
    )


def test_layers_from_a_terrain_and_from_a_dict():
    from tests.helpers import random_terrain

    terrain = random_terrain(np.random.default_rng(4), 6, 5, dx=2.0, dy=1.5)
    lay = ref.Layers.from_terrain(terrain)
    assert lay.cell_size_m == (2.0, 1.5) and lay.shape == (6, 5)
    for name in ref.LAYER_FIELDS:
        assert np.array_equal(getattr(lay, name), getattr(terrain, name))
    assert ref.move_cost(terrain, (1, 1), (3, 2), terrain.cell_size_m, 1.0) == ref.move_cost(
        lay, (1, 1), (3, 2), terrain.cell_size_m, 1.0
    )
    as_dict = {name: getattr(terrain, name) for name in ref.LAYER_FIELDS}
    assert ref.move_cost(as_dict, (1, 1), (3, 2), (2.0, 1.5)) == ref.move_cost(
        lay, (1, 1), (3, 2), (2.0, 1.5)
    )
    with pytest.raises(TypeError):
        ref.as_layers({"elevation": np.zeros((2, 2)), "slope": np.zeros((2, 2))})
    with pytest.raises(ValueError, match="cell size"):
        ref.move_allowed(ref.Layers(np.zeros((2, 2))), (0, 0), (0, 1), {"max_roll_percent": 10.0})


# --- the look-ahead reading -------------------------------------------------------------------


def test_lookahead_is_half_a_cell_along_the_heading():
    assert ref.lookahead_m((1.0, 0.0), (2.0, 3.0)) == pytest.approx(1.0)
    assert ref.lookahead_m((0.0, -1.0), (2.0, 3.0)) == pytest.approx(1.5)
    u = (2.0 / np.hypot(2.0, 3.0), 3.0 / np.hypot(2.0, 3.0))
    assert ref.lookahead_m(u, (2.0, 3.0)) == pytest.approx(np.hypot(2.0, 3.0) / 2)


def test_curve_cost_on_centres_equals_the_grid_rule_and_ignores_subdivision():
    rng = np.random.default_rng(11)
    shape, cell = (9, 9), (1.5, 1.0)
    lay = ref.Layers(
        elevation=rng.uniform(0, 3, shape),
        surface_cost=rng.uniform(1, 5, shape),
        theta=rng.uniform(0, 0.4, shape),
        slope_penalty=rng.uniform(0, 20, shape),
        potential=rng.uniform(0, 2, shape),
    )
    cells = [(1, 1), (2, 2), (2, 4), (4, 5), (6, 5), (6, 3), (8, 1), (7, 1)]
    centres = np.array([ref.cell_centre(c, cell) for c in cells])
    want = ref.path_cost(lay, cells, cell, risk_weight=0.7)
    got = ref.curve_cost(lay, centres, cell, risk_weight=0.7)
    np.testing.assert_allclose(got, want, rtol=1e-12)
    # Cutting every segment into 7 collinear pieces changes nothing.
    dense = [centres[0]]
    for p, q in itertools.pairwise(centres):
        dense.extend(p + (q - p) * k / 7 for k in range(1, 8))
    np.testing.assert_allclose(ref.curve_cost(lay, np.array(dense), cell, 0.7), want, rtol=1e-12)


def test_curve_cost_off_map_lookahead_uses_the_own_cell():
    shape, cell = (1, 3), (1.0, 1.0)
    lay = ref.Layers(elevation=np.zeros(shape), surface_cost=np.array([[1.0, 2.0, 4.0]]))
    # From x = 2.2 to 2.9 eastwards in the last cell: the look-ahead (+0.5) leaves at x = 3.
    t, _, _ = ref.curve_cost(lay, np.array([[2.2, 0.5], [2.9, 0.5]]), cell)
    assert t == pytest.approx(0.7 * 4.0)
    # From x = 0.2 to 0.9: the look-ahead runs 0.7 to 1.4, 0.3 m in cell 0 and 0.4 in cell 1.
    t, _, _ = ref.curve_cost(lay, np.array([[0.2, 0.5], [0.9, 0.5]]), cell)
    assert t == pytest.approx(0.3 * 1.0 + 0.4 * 2.0)

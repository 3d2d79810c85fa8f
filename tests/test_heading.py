"""Heading-dependent slope limits (issue #10 item 5) through the Python API, against the
independent reference `tests/reference_costs.py`: the planar ramp, a goal reachable only
sideways, the directed Dijkstra with limits and roll penalty (1e-9), the metrics' pitch and
roll, and the config parity of the new `Vehicle` fields."""

from __future__ import annotations

import itertools

import numpy as np
import offroad
import pytest
from offroad import Vehicle

from tests import reference_costs as ref
from tests.helpers import random_terrain

REL = 1e-9


def ramp_terrain(rows: int = 9, cols: int = 9, grade: float = 0.3, blocked=None):
    """A plane rising `grade` per metre northwards (row 0 highest), 1 m cells, its border
    rows blocked (they replicate their neighbours, which halves the gradient there)."""
    z = grade * (rows - 1 - np.arange(rows))[:, None] * np.ones((1, cols))
    obstacles = np.zeros((rows, cols), dtype=bool)
    obstacles[0, :] = obstacles[-1, :] = True
    if blocked is not None:
        obstacles |= blocked
    return offroad.Terrain(offroad.Dem(z, cell_size_m=1.0), obstacles=obstacles)


def test_a_30_percent_ramp_up_and_down_but_not_across():
    t = ramp_terrain()
    roll20 = Vehicle(max_roll_percent=20.0)
    for planner in offroad.PLANNERS:
        up = offroad.plan(t, (7, 4), (1, 4), planner, vehicle=roll20)
        down = offroad.plan(t, (1, 4), (7, 4), planner, vehicle=roll20)
        assert np.isfinite(up.cost_j) and np.isfinite(down.cost_j)
        assert np.all(np.diff(up.cells[:, 1]) == 0), planner  # straight up the fall line
        m = offroad.evaluate_cells(t, up.cells, vehicle=roll20)
        assert m.max_pitch_up_percent == pytest.approx(30.0, rel=1e-12)
        assert m.max_roll_percent == pytest.approx(0.0, abs=1e-12)
        if planner in ("optimal", "bounded", "ta-bvns"):
            continue  # their knight moves (±2, ±1) roll 13.4 %: a switchback can cross
        with pytest.raises(offroad.NoPathError):
            offroad.plan(t, (4, 0), (4, 8), planner, vehicle=roll20)
    # optimal crosses by a switchback whose every move rolls at most 20 %.
    r = offroad.plan(t, (4, 0), (4, 8), "optimal", vehicle=roll20)
    m = offroad.evaluate_cells(t, r.cells, vehicle=roll20)
    assert 13.0 < m.max_roll_percent <= 20.0
    assert offroad.evaluate_cells(t, [(4, 2), (4, 3)]).max_roll_percent == pytest.approx(30.0)


def test_a_goal_reachable_only_sideways_is_no_path():
    rows, cols = 5, 12
    walls = np.zeros((rows, cols), dtype=bool)
    walls[:, 3:9] = True
    walls[2, 3:9] = False  # a one-row passage across the ramp
    t = ramp_terrain(rows, cols, 0.3, walls)
    for planner in offroad.PLANNERS:
        assert np.isfinite(offroad.plan(t, (2, 0), (2, 11), planner).cost_j)
        with pytest.raises(offroad.NoPathError):
            offroad.plan(t, (2, 0), (2, 11), planner, vehicle=Vehicle(max_roll_percent=20.0))


def _case(seed: int):
    rng = np.random.default_rng(2000 + seed)
    dx, dy = (1.0, 1.0) if seed % 2 == 0 else (1.4, 0.8)
    t = random_terrain(rng, 9 + seed % 3, 10, dx=dx, dy=dy, obstacle_fraction=0.1, relief_m=1.5)
    free = np.argwhere(~t.impassable)
    a, b = rng.choice(len(free), size=2, replace=False)
    limits = Vehicle(
        max_pitch_up_percent=[None, 25.0, 35.0][seed % 3],
        max_pitch_down_percent=[30.0, None, 20.0][seed % 3],
        max_roll_percent=[20.0, 30.0, None][seed % 3],
        roll_penalty=[0.0, 40.0, 5.0][seed % 3],
    )
    return t, ref.as_layers(t), tuple(map(int, free[a])), tuple(map(int, free[b])), limits


@pytest.mark.parametrize("seed", range(12))
def test_optimal_equals_the_directed_dijkstra_with_limits(seed):
    t, lay, start, goal, vehicle = _case(seed)
    rw = 0.01 * (seed % 2)
    best = {}
    for moves in (24, 8):
        dist = ref.dijkstra(lay, start, t.cell_size_m, moves, rw, limits=vehicle)
        want = float(dist[goal])
        kw = {"risk_weight": rw, "optimal_neighbourhood": moves}
        if not np.isfinite(want):
            with pytest.raises(offroad.NoPathError):
                offroad.plan(t, start, goal, "optimal", vehicle=vehicle, **kw)
            continue
        r = offroad.plan(t, start, goal, "optimal", vehicle=vehicle, **kw)
        assert r.cost_j == pytest.approx(want, rel=REL), moves
        cells = [tuple(map(int, c)) for c in r.cells]
        assert all(
            ref.move_allowed(lay, a, b, vehicle, t.cell_size_m)
            for a, b in itertools.pairwise(cells)
        )
        assert r.cost_j == pytest.approx(
            ref.path_cost(lay, cells, t.cell_size_m, rw, vehicle)[2], rel=REL
        )
        best[moves] = r.cost_j
    if len(best) == 2:
        assert best[24] <= best[8] * (1 + 1e-12)


@pytest.mark.parametrize("seed", range(6))
def test_every_planner_keeps_the_limits_and_reports_the_reference_j(seed):
    t, lay, start, goal, vehicle = _case(seed)
    for planner in offroad.PLANNERS:
        try:
            r = offroad.plan(t, start, goal, planner, vehicle=vehicle)
        except offroad.NoPathError:
            continue
        cells = [tuple(map(int, c)) for c in r.cells]
        for a, b in itertools.pairwise(cells):
            assert ref.move_allowed(lay, a, b, vehicle, t.cell_size_m), (planner, a, b)
        want = ref.path_cost(lay, cells, t.cell_size_m, 0.0, vehicle)
        assert r.terrain_cost == pytest.approx(want[0], rel=REL), planner
        m = offroad.evaluate_cells(t, r.cells, vehicle=vehicle)
        assert m.cost_j == pytest.approx(want[2], rel=REL), planner
        centres = np.column_stack(
            [(r.cells[:, 1] + 0.5) * t.cell_size_m[0], (r.cells[:, 0] + 0.5) * t.cell_size_m[1]]
        )
        ext = ref.polyline_extremes(lay, centres, t.cell_size_m)
        for key, value in ext.items():
            assert getattr(m, key) == pytest.approx(value, rel=1e-12, abs=1e-12), (planner, key)


def test_metrics_pitch_and_roll_of_a_polyline():
    rng = np.random.default_rng(5)
    t = random_terrain(rng, 8, 9, dx=1.3, dy=0.7, obstacle_fraction=0.0, relief_m=0.3)
    lay = ref.as_layers(t)
    rows, cols = t.shape
    dx, dy = t.cell_size_m
    for _ in range(20):
        n = int(rng.integers(2, 6))
        ref_pts = np.column_stack(
            [rng.uniform(0.01, cols * dx - 0.01, n), rng.uniform(0.01, rows * dy - 0.01, n)]
        )
        local = np.column_stack([ref_pts[:, 0], -ref_pts[:, 1]])
        v = Vehicle(roll_penalty=7.0)
        m = offroad.evaluate_xy(t, t.dem.local_to_xy(local), vehicle=v)
        ext = ref.polyline_extremes(lay, ref_pts, t.cell_size_m)
        for key, value in ext.items():
            assert getattr(m, key) == pytest.approx(value, rel=1e-12, abs=1e-12), key
        terrain, _, _ = ref.curve_cost(lay, ref_pts, t.cell_size_m, 0.0, v)
        assert m.terrain_cost == pytest.approx(terrain, rel=REL)


def test_vehicle_limits_are_plain_fields_and_off_by_default():
    v = Vehicle()
    assert (v.max_pitch_up_percent, v.max_pitch_down_percent, v.max_roll_percent) == (None,) * 3
    assert v.roll_penalty == 0.0
    sc = offroad.scenarios.paper(50)
    plain = offroad.plan(sc.terrain, sc.start, sc.goal, "optimal")
    off = offroad.plan(sc.terrain, sc.start, sc.goal, "optimal", vehicle=Vehicle())
    assert plain.cost_j == off.cost_j and np.array_equal(plain.cells, off.cells)


def test_the_smoothed_path_reports_heading_violations():
    """The smoother's result is checked against the same limits on every segment of its
    samples: a route straight up the 30 % ramp breaks a 25 % pitch-up limit (kind
    "pitch_up"), and keeps a 35 % one."""
    t = ramp_terrain(12, 7)
    narrow = Vehicle(width_m=0.5)  # clear of the blocked border rows
    r = offroad.plan(t, (10, 3), (1, 3), "astar-2d", smooth=True, vehicle=narrow)
    assert r.smoothed.feasible, r.smoothed.violations
    weak = Vehicle(width_m=0.5, max_pitch_up_percent=25.0)
    s = offroad.smooth(t, r, vehicle=weak)
    kinds = {v.kind for v in s.violations}
    assert not s.feasible and kinds == {"pitch_up"}
    assert all(v.value > 25.0 and v.limit == 25.0 for v in s.violations)
    assert offroad.smooth(t, r, vehicle=Vehicle(width_m=0.5, max_pitch_up_percent=35.0)).feasible
    # Down the ramp breaks only a pitch-down limit.
    r = offroad.plan(t, (1, 3), (10, 3), "astar-2d")
    down = Vehicle(width_m=0.5, max_pitch_down_percent=25.0)
    assert {v.kind for v in offroad.smooth(t, r, vehicle=down).violations} == {"pitch_down"}


def test_cli_flags_set_the_vehicle_limits(tmp_path, capsys):
    """`offroad plan --max-roll-percent 10` on a 30 % ramp (15 % on its border rows, which
    replicate their neighbours): no path across it (exit 1), a path without the flag; the
    pitch flags reach the vehicle too."""
    from offroad import cli
    from offroad.cli._common import vehicle_from_args

    rows, cols = 5, 12
    z = 0.3 * (rows - 1 - np.arange(rows))[:, None] * np.ones((1, cols))
    np.save(tmp_path / "ramp.npy", z)
    dem = str(tmp_path / "ramp.npy")
    args = ["plan", dem, "--start", "2,0", "--goal", "2,11", "--planner", "astar-2d"]
    assert cli.main([*args, "--json"]) == 0
    assert cli.main([*args, "--max-roll-percent", "10", "--json"]) == 1
    assert "no_path" in capsys.readouterr().out
    ns = cli.build_parser().parse_args(
        [*args, "--max-pitch-up-percent", "35", "--max-pitch-down-percent", "12"]
    )
    v = vehicle_from_args(ns)
    assert (v.max_pitch_up_percent, v.max_pitch_down_percent, v.max_roll_percent) == (
        35.0,
        12.0,
        None,
    )

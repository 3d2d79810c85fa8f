"""MovingAI conformance: the published optimal lengths (8-connected, √2 diagonals,
no corner cutting) are reproduced by `astar-2d` on a flat unit-cost terrain and by
`plan_on_costmap` on a unit-cost raster. The data is read from ../shared at test time.
"""

from __future__ import annotations

import numpy as np
import offroad
import pytest

from tests.helpers import MOVINGAI

MAPS = ["dao/arena2", "maze/maze512-1-0", "random/random512-10-0", "room/8room_000"]
PER_MAP = 75  # 300 scenarios in all, spread over the buckets

pytestmark = pytest.mark.skipif(
    not MOVINGAI.is_dir(), reason="shared MovingAI benchmarks not present"
)


def read_map(path):
    lines = path.read_text(encoding="ascii").replace("\r", "").split("\n")
    assert lines[0].startswith("type octile")
    height = int(lines[1].split()[1])
    width = int(lines[2].split()[1])
    assert lines[3].strip() == "map"
    rows = lines[4 : 4 + height]
    grid = np.array([[ch in ".GS" for ch in row[:width]] for row in rows], dtype=bool)
    assert grid.shape == (height, width)
    return grid  # True = passable


def read_scenarios(path, n):
    rows = []
    for line in path.read_text(encoding="ascii").replace("\r", "").split("\n")[1:]:
        if not line.strip():
            continue
        f = line.split("\t")
        rows.append((int(f[0]), int(f[5]), int(f[4]), int(f[7]), int(f[6]), float(f[8])))
    step = max(1, len(rows) // n)
    return rows[::step][:n]  # (bucket, start_row, start_col, goal_row, goal_col, optimal)


@pytest.fixture(scope="module", params=MAPS)
def movingai_map(request):
    name = request.param
    grid = read_map(MOVINGAI / f"{name}.map")
    scen = read_scenarios(MOVINGAI / f"{name}.map.scen", PER_MAP)
    return name, grid, scen


def test_plan_on_costmap_reproduces_optimal_lengths(movingai_map):
    _, grid, scen = movingai_map
    cost = np.where(grid, 1.0, np.inf)
    for _, sr, sc, gr, gc, optimal in scen:
        r = offroad.plan_on_costmap(cost, (sr, sc), (gr, gc), record_closed=False)
        assert abs(r.cost_j - optimal) < 1e-4, (sr, sc, gr, gc)
        assert tuple(r.cells[0]) == (sr, sc) and tuple(r.cells[-1]) == (gr, gc)


def test_astar_2d_reproduces_optimal_lengths(movingai_map):
    _, grid, scen = movingai_map
    dem = offroad.Dem(np.zeros(grid.shape), cell_size_m=1.0)
    terrain = offroad.Terrain(dem, obstacles=~grid)
    for _, sr, sc, gr, gc, optimal in scen:
        r = offroad.plan(terrain, (sr, sc), (gr, gc), planner="astar-2d", record_closed=False)
        assert abs(r.length_m - optimal) < 1e-4, (sr, sc, gr, gc)

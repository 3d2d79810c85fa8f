"""MovingAI conformance: the published optimal lengths (8-connected, √2 diagonals,
no corner cutting) are reproduced by `astar-2d` on a flat unit-cost terrain and by
`plan_on_costmap` on a unit-cost raster.

The map `arena2` is vendored in tests/data/movingai/ and always checked: missing data
fail the tests. The three 512 × 512 maps of ../shared/benchmarks/movingai/ are an
extra, skipped (with the reason) when that folder is absent.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import offroad
import pytest

from tests.helpers import MOVINGAI, MOVINGAI_VENDORED

VENDORED = ["arena2"]
SHARED = ["maze/maze512-1-0", "random/random512-10-0", "room/8room_000"]
PER_MAP = 75  # scenarios per map and test, spread over the buckets


def read_map(path: Path) -> np.ndarray:
    lines = path.read_text(encoding="ascii").replace("\r", "").split("\n")
    assert lines[0].startswith("type octile")
    height = int(lines[1].split()[1])
    width = int(lines[2].split()[1])
    assert lines[3].strip() == "map"
    rows = lines[4 : 4 + height]
    grid = np.array([[ch in ".GS" for ch in row[:width]] for row in rows], dtype=bool)
    assert grid.shape == (height, width)
    return grid  # True = passable


def read_scenarios(path: Path, n: int) -> list[tuple[int, int, int, int, int, float]]:
    rows = []
    for line in path.read_text(encoding="ascii").replace("\r", "").split("\n")[1:]:
        if not line.strip():
            continue
        f = line.split("\t")
        rows.append((int(f[0]), int(f[5]), int(f[4]), int(f[7]), int(f[6]), float(f[8])))
    step = max(1, len(rows) // n)
    return rows[::step][:n]  # (bucket, start_row, start_col, goal_row, goal_col, optimal)


def load(folder: Path, name: str):
    map_path = folder / f"{name}.map"
    scen_path = folder / f"{name}.map.scen"
    for p in (map_path, scen_path):
        assert p.is_file(), f"MovingAI data missing: {p}"
    scen = read_scenarios(scen_path, PER_MAP)
    assert len(scen) == PER_MAP, f"{scen_path} holds fewer than {PER_MAP} scenarios"
    return read_map(map_path), scen


def vendored(name: str):
    """The vendored map: its absence is a failure, never a skip."""
    return load(MOVINGAI_VENDORED, name)


def shared(name: str):
    if not MOVINGAI.is_dir():
        pytest.skip(
            f"extra MovingAI maps not present: {MOVINGAI} is absent "
            "(the vendored arena2 map is checked regardless)"
        )
    return load(MOVINGAI, name)


MAPS = [pytest.param((vendored, n), id=n) for n in VENDORED] + [
    pytest.param((shared, n), id=n) for n in SHARED
]


@pytest.fixture(scope="module", params=MAPS)
def movingai_map(request):
    source, name = request.param
    return source(name)


def test_plan_on_costmap_reproduces_optimal_lengths(movingai_map) -> None:
    grid, scen = movingai_map
    cost = np.where(grid, 1.0, np.inf)
    for _, sr, sc, gr, gc, optimal in scen:
        r = offroad.plan_on_costmap(cost, (sr, sc), (gr, gc), record_closed=False)
        assert abs(r.cost_j - optimal) < 1e-4, (sr, sc, gr, gc)
        assert tuple(r.cells[0]) == (sr, sc) and tuple(r.cells[-1]) == (gr, gc)


def test_astar_2d_reproduces_optimal_lengths(movingai_map) -> None:
    grid, scen = movingai_map
    dem = offroad.Dem(np.zeros(grid.shape), cell_size_m=1.0)
    terrain = offroad.Terrain(dem, obstacles=~grid)
    for _, sr, sc, gr, gc, optimal in scen:
        r = offroad.plan(terrain, (sr, sc), (gr, gc), planner="astar-2d", record_closed=False)
        assert abs(r.length_m - optimal) < 1e-4, (sr, sc, gr, gc)


def test_missing_vendored_data_fail_instead_of_skipping(tmp_path: Path) -> None:
    # A skip is a BaseException, not an Exception: catch everything to tell them apart.
    try:
        load(tmp_path, "arena2")
    except BaseException as e:
        assert type(e) is AssertionError and "MovingAI data missing" in str(e), repr(e)
    else:
        pytest.fail("loading from an empty folder did not fail")

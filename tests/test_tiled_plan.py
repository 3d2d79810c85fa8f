"""`offroad.tiled.plan` (issue #12 item 3): on layers files of
`offroad.tiled.build_layers`, `mode="exact"` equals the in-memory `optimal` to 1e-9
(heading limits, both move sets, risk), `mode="corridor"` is within 2 % of it, every
`lower_bound` is at most J*, the path is a chain of moves over passable cells whose
re-summed J is the search's; the memory budget and bad input are typed errors."""

from __future__ import annotations

import itertools
import warnings
from pathlib import Path

import numpy as np
import offroad
import pytest
import rasterio
from affine import Affine
from offroad.tiled import build_layers
from offroad.tiled.plan import plan


def _dem(path: Path, n: int, seed: int) -> Path:
    """Rolling relief with steep bumps (impassable slopes) in a projected CRS."""
    rng = np.random.default_rng(seed)
    yy, xx = np.mgrid[0:n, 0:n].astype(float)
    z = 50 + 8 * np.sin(xx / 37.0) * np.cos(yy / 23.0) + 0.02 * xx
    for _ in range(6):
        cy, cx = rng.uniform(0, n, 2)
        r = rng.uniform(n / 30, n / 12)
        z += rng.uniform(8, 20) * np.exp(-((yy - cy) ** 2 + (xx - cx) ** 2) / (2 * r * r))
    z += rng.normal(0, 0.03, z.shape)
    profile = dict(
        driver="GTiff", height=n, width=n, count=1, dtype="float32", nodata=-9999.0,
        crs="EPSG:32633", transform=Affine(1.0, 0.0, 400000.0, 0.0, -1.0, 4500000.0),
    )  # fmt: skip
    with rasterio.open(path, "w", **profile) as ds:
        ds.write(z.astype(np.float32), 1)
    return path


@pytest.fixture(scope="module")
def maps(tmp_path_factory: pytest.TempPathFactory):
    d = tmp_path_factory.mktemp("tiled_plan")
    out = {}
    for n, seed in [(300, 1), (300, 2), (2048, 3)]:
        dem = _dem(d / f"dem_{n}_{seed}.tif", n, seed)
        layers = d / f"layers_{n}_{seed}.tif"
        build_layers(dem, layers, tile_px=512, progress=False)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", offroad.fit.FitWarning)
            terrain = offroad.Terrain(offroad.load_dem(dem))
        out[(n, seed)] = (terrain, layers)
    return out


def _ends(terrain, rng):
    open_cells = np.argwhere(~terrain.impassable)
    n = terrain.shape[0]
    corner = open_cells[np.argmin(open_cells.sum(axis=1))]
    far = open_cells[np.argmax(open_cells.sum(axis=1))]
    a, b = tuple(map(int, corner)), tuple(map(int, far))
    mid = tuple(map(int, open_cells[rng.integers(len(open_cells))]))
    return [(a, b), (mid, b) if mid != b else (a, b)] if n < 1000 else [(a, b)]


def _check_path(terrain, res, a, b):
    cells = res.cells
    assert tuple(cells[0]) == a and tuple(cells[-1]) == b
    steps = np.abs(np.diff(cells, axis=0))
    assert (steps.max(axis=1) <= 2).all() and (steps.max(axis=1) >= 1).all()
    assert not terrain.impassable[cells[:, 0], cells[:, 1]].any()
    # The re-summed J is the search's label (independent sums of the same moves).
    assert res.cost_j == pytest.approx(res.search_cost, rel=1e-9)


CASES = [
    ((300, 1), {}, None),
    ((300, 2), {"optimal_neighbourhood": 8, "risk_weight": 0.5}, None),
    ((300, 1), {}, {"max_pitch_up_percent": 25.0, "max_roll_percent": 30.0, "roll_penalty": 2.0}),
    ((2048, 3), {}, None),
]


@pytest.mark.parametrize(("key", "options", "limits"), CASES)
def test_exact_equals_in_memory_optimal_and_corridor_is_close(maps, key, options, limits):
    terrain, layers = maps[key]
    vehicle = offroad.Vehicle(**limits) if limits else offroad.Vehicle()
    tile = 256 if key[0] > 1000 else 64
    for a, b in _ends(terrain, np.random.default_rng(key[1])):
        want = offroad.plan(
            terrain, a, b, "optimal", vehicle=vehicle, record_closed=False, **options
        )
        exact = plan(
            layers, a, b, mode="exact", tile_px=tile, vehicle=vehicle, progress=False, **options
        )
        assert exact.planner == "tiled-exact"
        assert exact.cost_j == pytest.approx(want.cost_j, rel=1e-9)
        assert exact.lower_bound == pytest.approx(want.cost_j, rel=1e-9) and exact.gap_bound < 1e-9
        _check_path(terrain, exact, a, b)
        corridor = plan(layers, a, b, tile_px=tile, vehicle=vehicle, progress=False, **options)
        assert corridor.planner == "tiled-corridor"
        assert want.cost_j * (1 - 1e-9) <= corridor.cost_j <= 1.02 * want.cost_j
        assert corridor.lower_bound <= want.cost_j * (1 + 1e-12)
        assert corridor.gap_bound == pytest.approx(corridor.cost_j / corridor.lower_bound - 1)
        _check_path(terrain, corridor, a, b)
        # xy in the DEM's CRS: the cell centres of the path.
        np.testing.assert_allclose(exact.xy, terrain.dem.cell_to_xy(exact.cells))


def test_memory_budget_and_bad_input_are_typed_errors(maps, tmp_path):
    terrain, layers = maps[(300, 1)]
    a = tuple(map(int, np.argwhere(~terrain.impassable)[0]))
    b = tuple(map(int, np.argwhere(~terrain.impassable)[-1]))
    with pytest.raises(offroad.InvalidParameterError, match="memory_gb is too small"):
        plan(layers, a, b, memory_gb=0.001, tile_px=256)
    with pytest.raises(offroad.InvalidParameterError, match="memory_gb must be"):
        plan(layers, a, b, memory_gb=-1)
    with pytest.raises(offroad.InvalidParameterError, match="mode must be"):
        plan(layers, a, b, mode="fast")  # type: ignore[arg-type]
    with pytest.raises(offroad.InvalidInputError, match="outside the map"):
        plan(layers, a, (300, 5))
    blocked = np.argwhere(terrain.impassable)
    if len(blocked):
        with pytest.raises(offroad.GoalBlockedError):
            plan(layers, a, tuple(map(int, blocked[0])))
    with pytest.raises(offroad.InvalidParameterError, match="inflate_by_vehicle"):
        plan(layers, a, b, inflate_by_vehicle=True)
    with pytest.raises(offroad.InvalidParameterError, match="tile_px"):
        plan(layers, a, b, tile_px=3)
    for gain in (-0.1, 1.0, float("nan"), "much", True):
        with pytest.raises(offroad.InvalidParameterError, match="widen_gain"):
            plan(layers, a, b, widen_gain=gain)  # type: ignore[arg-type]
    dem_only = _dem(tmp_path / "plain.tif", 40, 9)
    with pytest.raises(offroad.InvalidInputError, match="not a layers file"):
        plan(dem_only, (1, 1), (30, 30))
    with pytest.raises(offroad.InvalidInputError, match="no such layers file"):
        plan(tmp_path / "missing.tif", (1, 1), (30, 30))


def test_a_wall_without_a_gap_is_no_path(tmp_path):
    n = 200
    z = np.zeros((n, n), dtype=np.float32)
    z[:, 100:103] = 500.0  # a cliff across the map: too steep to cross
    dem = tmp_path / "wall.tif"
    profile = dict(
        driver="GTiff", height=n, width=n, count=1, dtype="float32",
        crs="EPSG:32633", transform=Affine(1.0, 0.0, 0.0, 0.0, -1.0, float(n)),
    )  # fmt: skip
    with rasterio.open(dem, "w", **profile) as ds:
        ds.write(z, 1)
    layers = tmp_path / "wall_layers.tif"
    build_layers(dem, layers, tile_px=64, progress=False)
    for mode in ("exact", "corridor"):
        with pytest.raises(offroad.NoPathError):
            plan(layers, (5, 5), (190, 190), mode=mode, tile_px=64, progress=False)


def test_a_full_disk_for_the_tile_states_is_a_typed_error(tmp_path, monkeypatch):
    """A state that cannot be spilled (no space left) stops the search with a
    TooLargeError naming the directory, the space a whole-map search needs and TMPDIR."""
    import errno

    from offroad.tiled import search

    def no_space(*args, **kwargs):
        raise OSError(errno.ENOSPC, "No space left on device")

    tiling = search.Tiling((1000, 1000), 100)
    states = search._States(tiling, budget=1, workdir=tmp_path)  # every second state spills
    states.get((0, 0))
    states.dirty.add((0, 0))
    monkeypatch.setattr(search.np, "savez", no_space)
    with pytest.raises(
        offroad.TooLargeError, match=r"tile states in .*No space left.*up to 10 MB.*TMPDIR"
    ):
        states.get((0, 1))
    assert not list(tmp_path.iterdir())


def test_a_smaller_widen_gain_never_gives_a_dearer_corridor(maps):
    """The bands are the same doublings whatever `widen_gain`; a smaller gain only runs
    more of them and keeps the cheapest, so its J is never higher; every J stays at or
    above the exact optimum."""
    terrain, layers = maps[(2048, 3)]
    (a, b), *_ = _ends(terrain, np.random.default_rng(0))
    want = offroad.plan(terrain, a, b, "optimal", record_closed=False).cost_j
    js = [plan(layers, a, b, widen_gain=g, progress=False).cost_j for g in (0.0, 1e-3, 0.05, 0.5)]
    assert all(x <= y * (1 + 1e-12) for x, y in itertools.pairwise(js)), js
    assert want * (1 - 1e-9) <= js[0] and js[-1] <= 1.02 * want, (want, js)
    one = plan(layers, a, b, max_widen=0, progress=False).cost_j
    assert one >= js[0] * (1 - 1e-12)

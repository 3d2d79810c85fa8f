"""Paper scenarios (D14): determinism, every layer exercised, a passable corridor."""

from __future__ import annotations

from functools import cache

import numpy as np
import pytest
from offroad import InvalidParameterError
from offroad.config import OBSTACLE_CODE, WATER_CODE
from offroad.scenarios import Scenario, layer_fractions, paper, paper_inputs

from tests.helpers import connected


@cache
def _paper(size: int, seed: int = 0) -> Scenario:
    return paper(size, seed=seed)


@pytest.mark.parametrize("size", [50, 100, 200])
def test_paper_setup_matches_sec_7_1(size: int) -> None:
    sc = _paper(size)
    assert sc.terrain.shape == (size, size)
    assert sc.terrain.cell_size_m == (1.0, 1.0)
    assert sc.start == (5, 5)
    assert sc.goal == (size - 5, size - 5)
    assert sc.size_m == size and sc.seed == 0
    assert sc.name == f"paper-{size}m-seed0"
    assert sc.terrain.params.water_level_m == 0.2


def test_fifty_metre_map_uses_the_papers_cells() -> None:
    sc = _paper(50)
    assert (sc.start, sc.goal) == ((5, 5), (45, 45))


@pytest.mark.parametrize("size", [50, 100, 200])
def test_every_layer_is_exercised(size: int) -> None:
    t = _paper(size).terrain
    fr = layer_fractions(t)
    expected = {"impassable", "water", "obstacle", "too_steep", "undulating"}
    expected |= {s.name for s in t.params.surfaces}
    assert set(fr) == expected
    for name, value in fr.items():
        assert value > 0.0, name
    # Most of the map is passable, as in the paper's figures.
    assert fr["impassable"] < 0.3
    assert (t.slope_percent > 40.0).any()  # steep flanks
    assert (t.elevation < 0.2).any()  # a lake
    assert (t.sigma[~t.impassable] > 0.5).any()  # rough patches
    assert np.isfinite(t.potential).all() and t.potential.max() > 1e5


@pytest.mark.parametrize("size", [20, 37, 50, 100, 200])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_start_and_goal_are_connected(size: int, seed: int) -> None:
    sc = _paper(size, seed)
    imp = sc.terrain.impassable
    assert not imp[sc.start] and not imp[sc.goal]
    assert not sc.terrain.undulating[sc.start] and not sc.terrain.undulating[sc.goal]
    assert connected(imp, sc.start, sc.goal)


@pytest.mark.parametrize("size", [50, 200])
def test_same_seed_same_map_other_seed_other_map(size: int) -> None:
    a, b = paper_inputs(size, 3), paper_inputs(size, 3)
    c = paper_inputs(size, 4)
    for key in a:
        np.testing.assert_array_equal(a[key], b[key])
    assert not np.array_equal(a["elevation"], c["elevation"])
    assert not np.array_equal(a["surface"], c["surface"])
    t1, t2 = _paper(size, 0).terrain, paper(size, 0).terrain
    for name in ("elevation", "rolling_resistance", "potential", "impassable"):
        np.testing.assert_array_equal(t1.layer(name), t2.layer(name))


def test_inputs_are_consistent() -> None:
    inp = paper_inputs(100, 5)
    surface, fr, trees = inp["surface"], inp["rolling_resistance"], inp["obstacles"]
    assert surface.dtype == np.uint8 and trees.dtype == np.bool_
    np.testing.assert_array_equal(surface == OBSTACLE_CODE, trees)
    np.testing.assert_array_equal(surface == WATER_CODE, inp["elevation"] < 0.2)
    blocked = np.isin(surface, (WATER_CODE, OBSTACLE_CODE))
    assert np.isnan(fr[blocked]).all() and np.isfinite(fr[~blocked]).all()
    from offroad import CostParams

    for cls in CostParams().surfaces:
        vals = fr[surface == cls.code]
        assert vals.size > 0, cls.name
        assert vals.min() >= cls.fr_min and vals.max() <= cls.fr_max, cls.name


def test_terrain_uses_the_sampled_rolling_resistance() -> None:
    sc = _paper(50)
    inp = paper_inputs(50, 0)
    land = ~np.isnan(inp["rolling_resistance"])
    np.testing.assert_array_equal(
        sc.terrain.rolling_resistance[land], inp["rolling_resistance"][land]
    )
    np.testing.assert_array_equal(sc.terrain.surface, inp["surface"])


def test_layer_fractions_pinned_on_a_tiny_terrain() -> None:
    from offroad import CostParams, Dem, Terrain

    z = np.ones((4, 4))
    z[0, 0] = 0.0  # below the water level
    surface = np.full((4, 4), 4, dtype=np.uint8)
    surface[3, :2] = 5
    trees = np.zeros((4, 4), dtype=bool)
    trees[3, 3] = True
    surface[3, 3] = OBSTACLE_CODE
    t = Terrain(Dem(z), surface=surface, obstacles=trees, params=CostParams(water_level_m=0.5))
    fr = layer_fractions(t)
    assert fr["water"] == 1 / 16
    assert fr["obstacle"] == 1 / 16
    assert fr["sand"] == 2 / 16
    assert fr["smooth_gravel"] == 0.0
    assert fr["too_steep"] == float((t.slope_percent > 40).mean())
    assert fr["impassable"] == float(t.impassable.mean())


@pytest.mark.parametrize("bad", [19, 0, -5, 50.0, "50", True])
def test_bad_size_is_rejected(bad: object) -> None:
    with pytest.raises(InvalidParameterError, match="size_m"):
        paper(bad)  # type: ignore[arg-type]


def test_bad_seed_is_rejected() -> None:
    with pytest.raises(InvalidParameterError, match="seed"):
        paper(50, seed=-1)


def test_docs_table_is_current() -> None:
    from pathlib import Path

    from offroad.scenarios import scenarios_markdown

    doc = Path(__file__).resolve().parents[1] / "docs" / "scenarios.md"
    assert scenarios_markdown() in doc.read_text(encoding="utf-8")

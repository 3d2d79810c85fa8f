"""Issue #13 item 3, "Messages that help": a start, goal or via point on an impassable cell
says why — nodata, water, an obstacle, too steep, or (with the vehicle's footprint) the
impassable cell it is too close to and why that one is blocked — in `offroad.plan`,
`offroad.plan_route` and `offroad plan` (one line, exit 1, the point named as given)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import offroad
import pytest
from offroad import CostParams, Dem, Terrain
from offroad.landcover import landcover_layers
from offroad.planning import why_impassable


def run(*args: object) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "offroad", *map(str, args)],
        capture_output=True,
        text=True,
        timeout=600,
    )


def _map() -> dict[str, object]:
    """20 x 20 cells of 2 m with one cell of each cause."""
    z = np.zeros((20, 20))
    z[0, 0] = np.nan  # nodata
    z[10:14, 15:19] = np.arange(4)[:, None] * 4.0  # a 200 % step (4 m per 2 m cell)
    z[3, 12] = -1.0  # below the water level
    surface = np.full((20, 20), 4, dtype=np.uint8)
    surface[5, 5] = 6  # water
    surface[7, 2] = 7  # an obstacle code
    obstacles = np.zeros((20, 20), dtype=bool)
    obstacles[8, 8] = True  # the obstacle mask
    return {"z": z, "surface": surface, "obstacles": obstacles}


@pytest.fixture(scope="module")
def terrain() -> Terrain:
    m = _map()
    return Terrain(
        Dem(m["z"], cell_size_m=2.0),
        surface=m["surface"],
        obstacles=m["obstacles"],
        params=CostParams(water_level_m=-0.5),
    )


#: cell → the reason, exactly.
REASONS = {
    (0, 0): "nodata (no elevation)",
    (5, 5): "water (surface code 6)",
    (3, 12): "water (elevation -1 m below the water level -0.5 m)",
    (7, 2): "an obstacle (surface code 7)",
    (8, 8): "an obstacle (the obstacle mask)",
    (11, 16): "too steep (slope 200.0 % > the gradeability limit 40 %, on 2 x 2 m cells)",
}


@pytest.mark.parametrize(("cell", "reason"), REASONS.items(), ids=lambda v: str(v))
def test_why_impassable_names_each_cause(terrain: Terrain, cell, reason: str) -> None:
    assert bool(terrain.impassable[cell])
    assert why_impassable(terrain, cell) == reason


@pytest.mark.parametrize(("cell", "reason"), REASONS.items(), ids=lambda v: str(v))
def test_plan_says_why_for_the_start_and_the_goal(terrain: Terrain, cell, reason: str) -> None:
    with pytest.raises(offroad.StartBlockedError) as e:
        offroad.plan(terrain, cell, (18, 2), "optimal")
    assert str(e.value) == f"start {cell} is on an impassable cell: {reason}"
    with pytest.raises(offroad.GoalBlockedError) as e:
        offroad.plan(terrain, (18, 2), cell, "optimal")
    assert str(e.value) == f"goal {cell} is on an impassable cell: {reason}"


@pytest.mark.parametrize(("cell", "reason"), REASONS.items(), ids=lambda v: str(v))
def test_plan_route_says_why_for_every_waypoint(terrain: Terrain, cell, reason: str) -> None:
    a, b = (18, 2), (18, 10)
    with pytest.raises(offroad.StartBlockedError, match=r"^start ") as e:
        offroad.plan_route(terrain, [cell, a, b])
    assert str(e.value) == f"start {cell} is on an impassable cell: {reason}"
    with pytest.raises(offroad.WaypointBlockedError) as e:
        offroad.plan_route(terrain, [a, (18, 6), cell, b])
    assert str(e.value) == f"via point 2 {cell} is on an impassable cell: {reason}"
    with pytest.raises(offroad.GoalBlockedError) as e:
        offroad.plan_route(terrain, [a, b, cell])
    assert str(e.value) == f"goal {cell} is on an impassable cell: {reason}"


def test_several_causes_are_all_named() -> None:
    z = np.tile(-1.5 * np.arange(6.0)[:, None], (1, 6))  # 150 % down to the south
    surface = np.full((6, 6), 4, dtype=np.uint8)
    surface[2, 2] = 7
    t = Terrain(Dem(z), surface=surface, params=CostParams(water_level_m=0.0))
    assert why_impassable(t, (2, 2)) == (
        "water (elevation -3 m below the water level 0 m), an obstacle (surface code 7), "
        "too steep (slope 150.0 % > the gradeability limit 40 %, on 1 x 1 m cells)"
    )


def test_land_cover_classes_say_water_or_obstacle() -> None:
    dem = Dem(np.zeros((8, 8)))
    cover = np.full((8, 8), 10)
    cover[2, 2], cover[5, 5] = 80, 50
    surface, blocked = landcover_layers(dem, cover, {10: "dirt", 80: "water", 50: "impassable"})
    t = Terrain(dem, surface=surface, obstacles=blocked)
    assert why_impassable(t, (2, 2)) == "water (surface code 6)"
    assert why_impassable(t, (5, 5)) == "an obstacle (surface code 7)"


def test_rough_cells_are_not_blocked() -> None:
    """An undulating (rough) cell only raises the potential field (D5): planning from it
    works, so there is no "too rough" reason to give."""
    rng = np.random.default_rng(2)
    z = np.zeros((20, 20))
    z[8:12, 8:12] = rng.uniform(-0.3, 0.3, (4, 4))
    t = Terrain(Dem(z, cell_size_m=4.0), params=CostParams(undulation_threshold_m=0.05))
    assert bool(t.undulating[10, 10]) and not bool(t.impassable[10, 10])
    assert why_impassable(t, (10, 10)) is None
    r = offroad.plan(t, (10, 10), (2, 2), "optimal")
    assert tuple(r.cells[0]) == (10, 10)


def test_inside_the_footprint_names_the_nearest_blocked_cell(terrain: Terrain) -> None:
    # (8, 9) is beside the obstacle-mask cell (8, 8), its centre 1 m from that square: the
    # default vehicle's 1 m clearance passes (exactly the clearance), a 3 m wide one's
    # 1.5 m does not.
    wide = offroad.Vehicle(width_m=3.0)
    assert why_impassable(terrain, (8, 9), offroad.Vehicle(), inflate=True) is None
    why = why_impassable(terrain, (8, 9), wide, inflate=True)
    assert why == (
        "within the vehicle's clearance (1.5 m) of the impassable cell (8, 8), 1 m away: "
        "an obstacle (the obstacle mask)"
    )
    with pytest.raises(offroad.WaypointBlockedError) as e:
        offroad.plan_route(
            terrain, [(18, 2), (8, 9), (18, 10)], vehicle=wide, inflate_by_vehicle=True
        )
    assert str(e.value) == f"via point 1 (8, 9) is {why}"
    with pytest.raises(offroad.StartBlockedError) as e:
        offroad.plan(terrain, (8, 9), (18, 2), "optimal", vehicle=wide, inflate_by_vehicle=True)
    assert str(e.value).startswith("start (8, 9) is 1.000 m from an impassable cell")
    assert str(e.value).endswith(
        "; the nearest impassable cell is (8, 8): an obstacle (the obstacle mask)"
    )


def _npy(tmp: Path) -> Path:
    m = _map()
    path = tmp / "dem.npy"
    np.save(path, np.asarray(m["z"]))
    return path


@pytest.mark.parametrize(
    ("args", "line"),
    [
        (
            ("--start", "0,0", "--goal", "18,2"),
            "no path (start_blocked): start (0, 0) is on an impassable cell: nodata (no elevation)",
        ),
        (
            ("--start", "18,2", "--via", "12,17", "--goal", "18,10"),
            "no path (via_blocked): via point 1 (12, 17) is on an impassable cell: too steep "
            "(slope 200.0 % > the gradeability limit 40 %, on 2 x 2 m cells)",
        ),
        (
            # x, y of the centre of cell (0, 0): the point is named as given.
            ("--start", "18,2", "--goal-xy", "1,-1"),
            "no path (goal_blocked): goal (0, 0) at --goal-xy 1,-1 is on an impassable cell: "
            "nodata (no elevation)",
        ),
        (
            ("--start", "1,1", "--goal", "18,2", "--inflate-by-vehicle"),
            "no path (start_blocked): start (1, 1) is within the vehicle's clearance (1 m) of "
            "the impassable cell (0, 0), 1.41 m away: nodata (no elevation)",
        ),
    ],
    ids=["nodata", "steep-via", "xy-goal", "footprint"],
)
def test_the_command_line_says_why_on_one_line(tmp_path: Path, args, line: str) -> None:
    dem = _npy(tmp_path)
    # 2 m cells: the centre of (1, 1) is sqrt(2) m from the corner of (0, 0), outside the
    # default vehicle's 1 m clearance and inside that of a 3 m wide one (1.5 m).
    extra = ("--vehicle-width-m", "3") if "--inflate-by-vehicle" in args else ()
    p = run("plan", dem, "--cell-size-m", "2", *args, *extra)
    if extra:
        line = line.replace("clearance (1 m)", "clearance (1.5 m)")
    assert p.returncode == 1, p.stderr
    lines = [ln for ln in p.stderr.splitlines() if not ln.startswith("warning:")]
    assert lines == [line]
    assert "inflate_by_vehicle" not in p.stderr and "clip=" not in p.stderr
    j = run("plan", dem, "--cell-size-m", "2", *args, *extra, "--json")
    assert j.returncode == 1
    doc = json.loads(j.stdout)
    assert doc["found"] is False and doc["error"] == line.split(": ", 1)[1]

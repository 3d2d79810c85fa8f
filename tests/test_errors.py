"""The bad-input matrix of docs/errors.md: one test per row (API, ESRI ASCII files, CLI);
the GeoTIFF, .npy/.npz and missing-file rows are tested in tests/test_io.py.

Every bad input raises one `offroad.OffroadError` subclass with a message naming the
problem; the CLI prints one line on stderr and exits 2 (bad input) or 1 (no path).
"""

from __future__ import annotations

import numpy as np
import offroad
import pytest
from offroad import Dem, Terrain

Z = np.zeros((6, 6))


@pytest.fixture(scope="module")
def flat():
    return Terrain(Dem(Z))


@pytest.fixture(scope="module")
def walled():
    ob = np.zeros((6, 6), dtype=bool)
    ob[0, 0] = ob[5, 5] = True
    ob[:, 3] = True
    return Terrain(Dem(Z), obstacles=ob)


def _nan_at(r, c):
    z = Z.copy()
    z[r, c] = np.nan
    return z


# ------------------------------------------------------------------ DEM arrays and cell sizes

DEM_ROWS = [
    ("empty", lambda: Dem(np.zeros((0, 0))), offroad.InvalidInputError, "elevation is empty"),
    ("1x1", lambda: Dem(np.zeros((1, 1))), offroad.InvalidInputError, "at least 2 rows and 2"),
    ("1xN", lambda: Dem(np.zeros((1, 5))), offroad.InvalidInputError, "at least 2 rows and 2"),
    ("3-D", lambda: Dem(np.zeros((2, 2, 2))), offroad.InvalidInputError, "must be 2-D"),
    ("strings", lambda: Dem([["a", "b"], ["c", "d"]]), offroad.InvalidInputError, "numeric"),
    ("all NaN", lambda: Dem(np.full((3, 3), np.nan)), offroad.InvalidInputError, "all NaN"),
    ("inf", lambda: Dem(np.array([[0, np.inf], [0, 0]])), offroad.InvalidInputError, "±inf"),
    ("cell NaN", lambda: Dem(Z, cell_size_m=np.nan), offroad.InvalidInputError, "cell_size_m"),
    ("cell inf", lambda: Dem(Z, cell_size_m=np.inf), offroad.InvalidInputError, "cell_size_m"),
    ("cell 0", lambda: Dem(Z, cell_size_m=0.0), offroad.InvalidInputError, "finite and positive"),
    ("cell < 0", lambda: Dem(Z, cell_size_m=(1, -1)), offroad.InvalidInputError, "cell_size_m"),
    ("origin NaN", lambda: Dem(Z, origin=(np.nan, 0)), offroad.InvalidInputError, "origin"),
    (
        "cell far below the potential radius",
        lambda: Terrain(Dem(Z, cell_size_m=1e-9)),
        offroad.TooLargeError,
        "potential radius of 20 m spans",
    ),
    (
        "subnormal cell size (fuzz regression)",
        lambda: Terrain(Dem(Z, cell_size_m=(1.0, 5e-322))),
        offroad.TooLargeError,
        "at most 1024 cells",
    ),
]


@pytest.mark.parametrize(("row", "call", "exc", "match"), DEM_ROWS, ids=[r[0] for r in DEM_ROWS])
def test_bad_dem(row, call, exc, match) -> None:
    with pytest.raises(exc, match=match):
        call()


def test_partly_nan_dem_is_impassable_there_and_plannable_elsewhere() -> None:
    t = Terrain(Dem(_nan_at(2, 2)))
    assert t.impassable[2, 2] and t.impassable.sum() == 1
    with pytest.raises(offroad.StartBlockedError):
        offroad.plan(t, (2, 2), (5, 5))
    r = offroad.plan(t, (0, 0), (5, 5), planner="optimal")
    assert (2, 2) not in map(tuple, r.cells)


# ------------------------------------------------------------------ companion rasters and params

RASTER_ROWS = [
    ("f_r NaN", {"rolling_resistance": np.full((6, 6), np.nan)}, "rolling_resistance is NaN"),
    ("f_r inf", {"rolling_resistance": np.full((6, 6), np.inf)}, "rolling_resistance is inf"),
    ("f_r out of (0, 1)", {"rolling_resistance": np.full((6, 6), 2.0)}, "must lie in \\(0, 1\\)"),
    ("surface code unknown", {"surface": np.full((6, 6), 9)}, "surface code 9"),
    ("surface NaN", {"surface": np.full((6, 6), np.nan)}, "integer surface codes"),
    ("surface shape", {"surface": np.zeros((5, 6), int)}, "surface has shape \\(5, 6\\)"),
    ("obstacles not 0/1", {"obstacles": np.full((6, 6), 2)}, "boolean mask"),
    ("params not CostParams", {"params": {}}, "offroad.CostParams"),
    ("seed negative", {"seed": -1}, "seed must be an integer"),
]


@pytest.mark.parametrize(("row", "kw", "match"), RASTER_ROWS, ids=[r[0] for r in RASTER_ROWS])
def test_bad_companion_raster_or_argument(row, kw, match) -> None:
    with pytest.raises(offroad.InvalidInputError, match=match):
        Terrain(Dem(Z), **kw)


def test_cost_param_out_of_range() -> None:
    with pytest.raises(offroad.InvalidParameterError, match="rho_obs_m"):
        Terrain(Dem(Z), params=offroad.CostParams(rho_obs_m=-1.0))


@pytest.mark.parametrize(
    ("cost", "exc", "match"),
    [
        (np.full((4, 4), np.nan), offroad.StartBlockedError, "start \\(0, 0\\)"),
        (np.where(np.eye(4, k=1) > 0, -1.0, 1.0), offroad.InvalidInputError, "negative cost"),
        (np.ones((0, 3)), offroad.InvalidInputError, "non-empty 2-D"),
        (np.full((4, 4), "a"), offroad.InvalidInputError, "real numeric"),
    ],
    ids=["all NaN", "negative", "empty", "strings"],
)
def test_bad_cost_raster(cost, exc, match) -> None:
    with pytest.raises(exc, match=match):
        offroad.plan_on_costmap(cost, (0, 0), (3, 3))


def test_inf_in_a_cost_raster_blocks_the_cell() -> None:
    c = np.ones((3, 3))
    c[1, 1] = np.inf
    r = offroad.plan_on_costmap(c, (0, 0), (2, 2))
    assert (1, 1) not in map(tuple, r.cells)
    assert r.cost_j == pytest.approx(4.0, rel=1e-12)  # 4 orthogonal unit steps, no diagonal past it


# ------------------------------------------------------------------ start and goal

PLAN_ROWS = [
    ("start outside", (-1, 0), (5, 5), offroad.StartOutsideMapError, "outside the map of 6 rows"),
    ("goal outside", (1, 1), (6, 5), offroad.GoalOutsideMapError, "goal \\(6, 5\\) is outside"),
    ("start not integer", (0.5, 0), (5, 5), offroad.InvalidInputError, "pair of integers"),
    ("start not a pair", "ab", (5, 5), offroad.InvalidInputError, "pair of integers"),
    ("start on obstacle", (0, 0), (1, 1), offroad.StartBlockedError, "impassable"),
    ("goal on obstacle", (1, 1), (5, 5), offroad.GoalBlockedError, "impassable"),
    ("unreachable goal", (1, 1), (1, 5), offroad.NoPathError, "exhausted every reachable"),
]


@pytest.mark.parametrize(
    ("row", "start", "goal", "exc", "match"), PLAN_ROWS, ids=[r[0] for r in PLAN_ROWS]
)
@pytest.mark.parametrize("planner", offroad.PLANNERS)
def test_bad_endpoints(walled, planner, row, start, goal, exc, match) -> None:
    with pytest.raises(exc, match=match):
        offroad.plan(walled, start, goal, planner=planner)


@pytest.mark.parametrize("planner", offroad.PLANNERS)
def test_border_endpoints_and_start_equal_goal_are_fine(flat, planner) -> None:
    r = offroad.plan(flat, (0, 0), (5, 5), planner=planner)
    assert tuple(r.cells[0]) == (0, 0) and tuple(r.cells[-1]) == (5, 5)
    same = offroad.plan(flat, (0, 5), (0, 5), planner=planner)
    assert same.cells.tolist() == [[0, 5]] and same.cost_j == 0.0


# ------------------------------------------------------------------ options and parameters

OPTION_ROWS = [
    ("unknown planner", {"planner": "x"}, offroad.UnknownNameError, "unknown planner 'x'"),
    ("unknown smoother", {"smooth": True, "smoother": "x"}, offroad.UnknownNameError, "smoother"),
    ("unknown option", {"foo": 1}, offroad.InvalidParameterError, "unknown plan option"),
    ("alpha < 0", {"alpha": -1.0}, offroad.InvalidParameterError, "alpha must be"),
    ("alpha NaN", {"alpha": float("nan")}, offroad.InvalidParameterError, "alpha must be"),
    ("risk_weight < 0", {"risk_weight": -1.0}, offroad.InvalidParameterError, "risk_weight"),
    ("max_expansions < 1", {"max_expansions": -1}, offroad.InvalidParameterError, "at least 1"),
    ("max_expansions = 0", {"max_expansions": 0}, offroad.InvalidParameterError, "at least 1"),
    ("max_time_ms <= 0", {"max_time_ms": 0.0}, offroad.InvalidParameterError, "max_time_ms"),
    ("max_expansions hit", {"max_expansions": 1}, offroad.PlannerTimeoutError, "max_expansions=1"),
    (
        "optimal_neighbourhood",
        {"planner": "optimal", "optimal_neighbourhood": 5},
        offroad.InvalidParameterError,
        "8 or 24",
    ),
]


@pytest.mark.parametrize(
    ("row", "kw", "exc", "match"), OPTION_ROWS, ids=[r[0] for r in OPTION_ROWS]
)
def test_bad_options(flat, row, kw, exc, match) -> None:
    kw = dict(kw)
    planner = kw.pop("planner", "ta-bvns")
    with pytest.raises(exc, match=match):
        offroad.plan(flat, (0, 0), (5, 5), planner=planner, **kw)


@pytest.mark.parametrize(
    ("kw", "match"), [({"width_m": 0.0}, "width_m"), ({"max_curvature_per_m": -1.0}, "max_curv")]
)
def test_bad_vehicle(kw, match) -> None:
    with pytest.raises(offroad.InvalidParameterError, match=match):
        offroad.Vehicle(**kw)


@pytest.mark.parametrize(
    ("cells", "match"),
    [
        (np.zeros((0, 2), int), "non-empty n x 2"),
        (np.array([[0, 0], [9, 9]]), "outside the map"),
        (np.array([[0, 0], [5, 5]]), "not a grid move"),
    ],
    ids=["empty", "outside", "jump"],
)
def test_bad_path_to_smooth(flat, cells, match) -> None:
    with pytest.raises(offroad.InvalidInputError, match=match):
        offroad.smooth(flat, cells)


# ------------------------------------------------------------------ memory and internal errors


def test_a_dem_over_the_memory_budget_is_refused_before_allocating(monkeypatch) -> None:
    from offroad import terrain as terrain_mod

    monkeypatch.setattr(terrain_mod._core, "terrain_bytes_estimate", lambda r, c: 5 << 30)
    with pytest.raises(offroad.TooLargeError, match=r"needs about 5\.0 GiB .* budget of 1\.0 GiB"):
        Terrain(Dem(Z), memory_budget_gb=1.0)
    Terrain(Dem(Z))  # no budget, no check: the machine's memory is not read
    with pytest.raises(offroad.InvalidParameterError, match="memory_budget_gb"):
        Terrain(Dem(Z), memory_budget_gb=0)


def test_the_real_estimate_refuses_a_huge_shape_without_allocating() -> None:
    from offroad import _core

    # 10^6 x 10^6 cells: the estimate alone (75 B per cell) is 75 TB.
    assert _core.terrain_bytes_estimate(10**6, 10**6) > 7 * 10**13

    class Huge(Dem):  # a DEM that claims a huge shape without holding it
        __slots__ = ()

        @property
        def shape(self):
            return (10**6, 10**6)

    with pytest.raises(offroad.TooLargeError, match="1000000 x 1000000 DEM"):
        Terrain(Huge(Z), memory_budget_gb=8.0)


def test_a_panic_in_the_core_becomes_internal_error() -> None:
    from offroad import _core

    with pytest.raises(offroad.InternalError, match="please report this as a bug") as info:
        _core._panic_for_tests()
    assert "_panic_for_tests" not in _core.__all__  # a test hook, not part of the API
    assert "deliberate panic" in str(info.value)
    assert isinstance(info.value, offroad.OffroadError)


# ------------------------------------------------------------------ files
# The GeoTIFF rows (corrupt, truncated, rotated or sheared, multi-band, integer with nodata,
# near a pole), the missing file and the corrupt .npy/.npz are tested with the other loader
# tests in tests/test_io.py; the ESRI ASCII rows of the matrix are here.

ASC = "ncols 2\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\n"

FILE_ROWS = [
    ("asc truncated", "a.asc", (ASC + "1 2 3").encode(), "truncated ASCII grid"),
    ("asc too many values", "a.asc", (ASC + "1 2 3 4 5").encode(), "corrupt ASCII grid"),
    ("asc not a number", "a.asc", (ASC + "1 2 3 x").encode(), "'x' is not a number"),
    ("asc binary", "a.asc", b"\x00\xff garbage", "cannot read as an ASCII grid"),
    (
        "asc absurd size",
        "a.asc",
        b"ncols 1e9 nrows 1e9 xllcorner 0 yllcorner 0 cellsize 1 1 2",
        "more than the 4294967296",
    ),
    (
        "asc huge size, few values",
        "a.asc",
        b"ncols 60000 nrows 60000 xllcorner 0 yllcorner 0 cellsize 1 1 2",
        "expected 60000 × 60000 = 3600000000 values, found 2",
    ),
]


@pytest.mark.parametrize(
    ("row", "name", "content", "match"), FILE_ROWS, ids=[r[0] for r in FILE_ROWS]
)
def test_bad_files(tmp_path, row, name, content, match) -> None:
    p = tmp_path / name
    p.write_bytes(content)
    with pytest.raises(offroad.InvalidInputError, match=match) as info:
        offroad.load_dem(p)
    assert str(info.value).startswith(str(p))


# ------------------------------------------------------------------ CLI


@pytest.mark.parametrize(
    ("args", "rc", "needle"),
    [
        (["plan", "{dir}/missing.npy", "--start", "1,1", "--goal", "2,2"], 2, "no such file"),
        (["plan", "{dir}/bad.asc", "--start", "1,1", "--goal", "2,2"], 2, "truncated ASCII"),
        (
            ["plan", "{dir}/flat.npy", "--start", "9,9", "--goal", "2,2"],
            2,
            "start --start 9,9 is outside",
        ),
        (["plan", "{dir}/flat.npy", "--start", "1,1", "--goal", "1,1;"], 2, "--goal"),
        (["plan", "{dir}/flat.npy", "--start", "1,1", "--goal", "4,4", "--planner", "x"], 2, "x"),
        (["plan", "{dir}/wall.npy", "--start", "0,0", "--goal", "0,5"], 1, "no_path"),
    ],
    ids=["missing file", "corrupt file", "start outside", "bad cell", "bad planner", "no path"],
)
def test_cli_exit_status_and_one_line_error(tmp_path, capsys, args, rc, needle) -> None:
    from offroad import cli

    np.save(tmp_path / "flat.npy", Z)
    wall = Z.copy()
    wall[:, 3] = 100.0  # a cliff: impassable slope
    np.save(tmp_path / "wall.npy", wall)
    (tmp_path / "bad.asc").write_text(ASC + "1 2")
    # 1 m cells said explicitly: a bare .npy without a cell size would add a warning line.
    got = cli.main([a.format(dir=tmp_path) for a in args] + ["--cell-size-m", "1"])
    err = capsys.readouterr().err.strip().splitlines()
    assert got == rc, err
    assert len(err) == 1 and needle in err[0], err

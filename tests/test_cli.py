"""End-to-end runs of the `offroad` command (issue 5): outputs, schema, exit codes, atomic writes."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import offroad
import pytest
from offroad import routes

PNG = b"\x89PNG\r\n\x1a\n"


def _reject(constant):
    raise ValueError(f"non-strict JSON constant {constant}")


def loads(text):
    """json.loads that refuses NaN/Infinity: every document offroad writes is strict."""
    return json.loads(text, parse_constant=_reject)


def run(*args, cwd=None, check_rc=None):
    p = subprocess.run(
        [sys.executable, "-m", "offroad", *map(str, args)],
        capture_output=True,
        text=True,
        cwd=cwd,
        timeout=600,
    )
    if check_rc is not None:
        assert p.returncode == check_rc, (p.returncode, p.stdout, p.stderr)
    return p


@pytest.fixture(scope="module")
def jacksboro_tif(tmp_path_factory):
    """The Jacksboro fault DEM shipped with matplotlib (3 arc-second cells, row 0 north),
    written as a georeferenced GeoTIFF in geographic coordinates."""
    import rasterio
    from affine import Affine
    from matplotlib import cbook

    f = cbook.get_sample_data("jacksboro_fault_dem.npz")
    z = np.asarray(f["elevation"])
    west, north = float(f["xmin"]), max(float(f["ymin"]), float(f["ymax"]))
    path = tmp_path_factory.mktemp("dem") / "jacksboro.tif"
    profile = {
        "driver": "GTiff",
        "height": z.shape[0],
        "width": z.shape[1],
        "count": 1,
        "dtype": z.dtype,
        "crs": "EPSG:4326",
        "transform": Affine(float(f["dx"]), 0.0, west, 0.0, -float(f["dy"]), north),
    }
    with rasterio.open(path, "w", **profile) as dst:
        dst.write(z, 1)
    return path


def test_version_and_help():
    p = run("--version", check_rc=0)
    assert p.stdout.strip() == f"offroad {offroad.__version__}"
    for cmd in ("plan", "layers", "demo"):
        h = run(cmd, "--help", check_rc=0)
        assert "example" in h.stdout


def test_layers_on_a_scenario(tmp_path):
    run("layers", "--scenario", "paper-50", "--out", tmp_path, check_rc=0)
    pngs = sorted(tmp_path.glob("*.png"))
    assert pngs and all(p.read_bytes()[:8] == PNG and p.stat().st_size > 10_000 for p in pngs)
    assert (tmp_path / "slope_percent.tif").is_file()


def test_layers_on_a_geotiff(tmp_path, jacksboro_tif):
    import rasterio

    out = tmp_path / "layers"
    p = run("layers", jacksboro_tif, "--undulation-method", "roughness", "--out", out, check_rc=0)
    assert "74.57 x 92.47 m" in p.stdout or "74.5732 x 92.475 m" in p.stdout
    assert all(q.read_bytes()[:8] == PNG for q in out.glob("*.png"))
    with rasterio.open(jacksboro_tif) as src, rasterio.open(out / "slope_percent.tif") as lay:
        assert lay.crs == src.crs and lay.transform == src.transform and lay.shape == src.shape


def test_plan_json_validates_against_the_schema():
    import jsonschema

    p = run("plan", "--scenario", "paper-50", "--json", check_rc=0)
    doc = loads(p.stdout)
    jsonschema.validate(doc, routes.schema("plan"))
    assert doc["found"] and doc["planner"] == "bounded"  # the default planner
    assert doc["gap_bound"] is not None and doc["gap_bound"] <= 0.05 + 1e-12
    assert doc["path"]["cells"][0] == [5, 5] and doc["path"]["cells"][-1] == [45, 45]
    assert doc["feasible"] == (not doc["violations"])
    assert set(doc["times_ms"]) >= {"layers", "search", "filter", "smooth"}


def test_plan_on_a_geotiff(tmp_path, jacksboro_tif):
    import jsonschema

    dem = offroad.load_dem(jacksboro_tif)
    rows, cols = dem.shape
    start, goal = (5, 5), (rows - 6, cols - 6)
    out, csv = tmp_path / "route.geojson", tmp_path / "route.csv"
    p = run(
        "plan",
        jacksboro_tif,
        "--start",
        f"{start[0]},{start[1]}",
        "--goal",
        f"{goal[0]},{goal[1]}",
        "--undulation-method",
        "roughness",
        "--out",
        out,
        "--csv",
        csv,
        "--json",
        check_rc=0,
    )
    jsonschema.validate(loads(p.stdout), routes.schema("plan"))
    gj = loads(out.read_text())
    assert gj["type"] == "FeatureCollection" and "4326" in gj["crs"]["properties"]["name"]
    route, grid, *points = gj["features"]
    assert [p["properties"]["name"] for p in points] == ["start", "goal"]
    assert route["geometry"]["type"] == "LineString" and grid["properties"]["role"] == "grid_path"
    coords = np.array(route["geometry"]["coordinates"])
    assert coords.shape[1] == 3
    left, bottom, right, top = dem.bounds
    assert (coords[:, 0] >= left).all() and (coords[:, 0] <= right).all()
    assert (coords[:, 1] >= bottom).all() and (coords[:, 1] <= top).all()
    ends = dem.cell_to_xy(np.array([start, goal]))
    np.testing.assert_allclose(coords[0, :2], ends[0], atol=1e-9)
    np.testing.assert_allclose(coords[-1, :2], ends[1], atol=1e-9)
    for key in ("length_2d_m", "max_curvature", "terrain_cost", "feasible"):
        assert key in route["properties"]
    lines = csv.read_text().splitlines()
    assert lines[0] == "s_m,x,y,z_m,heading_rad,curvature_per_m" and len(lines) > 10
    # The same start and goal given as world coordinates and as lon/lat.
    (sx, sy), (gx, gy) = ends
    q = run(
        "plan",
        jacksboro_tif,
        "--start-xy",
        f"{sx},{sy}",
        "--goal-lonlat",
        f"{gx},{gy}",
        "--json",
        "--undulation-method",
        "roughness",
        check_rc=0,
    )
    assert loads(q.stdout)["path"]["cells"][0] == list(start)


def test_plan_writes_a_route_figure(tmp_path):
    png = tmp_path / "route.png"
    run("plan", "--scenario", "paper-50", "--plot", png, check_rc=0)
    assert png.read_bytes()[:8] == PNG and png.stat().st_size > 10_000


@pytest.mark.parametrize(
    ("args", "rc", "needle"),
    [
        (["plan", "missing.tif", "--start", "1,1", "--goal", "2,2"], 2, "missing.tif"),
        (["plan", "--scenario", "paper-50", "--planner", "dijkstra"], 2, "unknown planner"),
        (["plan", "--scenario", "paper-50", "--start", "1;1"], 2, "--start"),
        (["plan", "--scenario", "paper-50", "--start=-1,3"], 2, "start --start -1,3 is outside"),
        (
            ["plan", "--scenario", "paper-50", "--goal", "500,500"],
            2,
            "goal --goal 500,500 is outside the map: rows 0..49, cols 0..49",
        ),
        (["plan", "--scenario", "paper-50", "--max-expansions", "1"], 1, "timeout"),
        (["plan", "--scenario", "paper-50", "--vehicle-width-m", "-1"], 2, "width_m"),
        (["plan", "--scenario", "nowhere-1"], 2, "unknown scenario"),
        (["layers"], 2, "DEM"),
        (["frobnicate"], 2, "invalid choice"),
    ],
)
def test_exit_codes_and_one_line_errors(args, rc, needle, tmp_path):
    p = run(*args, cwd=tmp_path)
    assert p.returncode == rc, (p.stdout, p.stderr)
    err = p.stderr.strip().splitlines()
    assert len(err) == 1 and needle in err[0], p.stderr
    assert "Traceback" not in p.stderr


def test_blocked_start_exits_1(tmp_path):
    z = np.zeros((10, 10))
    obstacles = np.zeros((10, 10), dtype=np.uint8)
    obstacles[2, 2] = 1
    np.save(tmp_path / "flat.npy", z)
    dem = offroad.load_dem(tmp_path / "flat.npy", cell_size_m=1.0)
    offroad.io.write_geotiff(tmp_path / "obst.tif", obstacles, dem)
    p = run(
        "plan",
        tmp_path / "flat.npy",
        "--obstacles",
        tmp_path / "obst.tif",
        "--start",
        "2,2",
        "--goal",
        "8,8",
        "--json",
    )
    assert p.returncode == 1
    doc = loads(p.stdout)
    assert doc["found"] is False and doc["reason"] == "start_blocked"
    assert "start (2, 2) is on an impassable cell: an obstacle (the obstacle mask)" in doc["error"]
    import jsonschema

    jsonschema.validate(doc, routes.schema("plan"))


def test_no_partial_file_after_a_failure(tmp_path, monkeypatch):
    from offroad import _atomic, cli

    target = tmp_path / "route.geojson"
    with pytest.raises(RuntimeError):
        with _atomic.atomic_path(target) as tmp:
            tmp.write_text('{"type": "Feat')
            raise RuntimeError("disk full")
    assert not target.exists() and list(tmp_path.iterdir()) == []

    def boom(*a, **k):
        raise OSError("No space left on device")

    monkeypatch.setattr(routes, "route_csv", boom)
    rc = cli.main(["plan", "--scenario", "paper-50", "--csv", str(tmp_path / "r.csv")])
    assert rc == 2
    assert not (tmp_path / "r.csv").exists()
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]


def test_plan_summary_states_the_proven_gap() -> None:
    """The text summary gives the grid path's J and the gap its planner proves, the
    same numbers as the --json document's."""
    doc = loads(run("plan", "--scenario", "paper-50", "--json", check_rc=0).stdout)
    text = run("plan", "--scenario", "paper-50", check_rc=0).stdout
    j = doc["lower_bound"] * (1 + doc["gap_bound"])  # gap_bound = J / lower_bound - 1
    want = f"grid path J {j:.1f}: at most {doc['gap_bound']:.2%} above the optimum, proven"
    assert want in text, text
    assert doc["planner"] == "bounded" and doc["gap_bound"] <= 0.05

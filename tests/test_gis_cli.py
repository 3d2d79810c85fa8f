"""The GIS workflow from the shell (issue 13): real GeoTIFFs written with rasterio in a
projected CRS and in EPSG:4326, every output opened again and checked (CRS, bounds,
values), strict JSON, out-of-map points as usage errors, waypoints, exit codes."""

from __future__ import annotations

import csv
import io
import json
import re
import subprocess
import sys
from pathlib import Path

import jsonschema
import numpy as np
import offroad
import pytest
import rasterio
from affine import Affine
from offroad import routes

README = Path(__file__).resolve().parents[1] / "README.md"


def _reject(constant: str) -> None:
    raise ValueError(f"non-strict JSON constant {constant}")


def loads(text: str):
    return json.loads(text, parse_constant=_reject)


def run(*args: object, cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "offroad", *map(str, args)],
        capture_output=True,
        text=True,
        cwd=cwd,
        timeout=600,
    )


def _relief(rows: int, cols: int) -> np.ndarray:
    rng = np.random.default_rng(7)
    yy, xx = np.mgrid[0:rows, 0:cols].astype(float)
    z = 200.0 + 0.08 * xx + 2.0 * np.sin(xx / 9.0) * np.cos(yy / 11.0)
    return z + rng.normal(0.0, 0.01, z.shape)


@pytest.fixture(scope="module")
def gis(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """utm.tif: 60 x 80 cells of 2 m in EPSG:32614 with a nodata block; geo.tif: the same
    relief on 0.0001° cells in EPSG:4326 (about 9.3 x 11.1 m)."""
    d = tmp_path_factory.mktemp("gis")
    z = _relief(60, 80)
    z[20:30, 30:36] = -9999.0
    profile = {
        "driver": "GTiff",
        "height": 60,
        "width": 80,
        "count": 1,
        "dtype": "float32",
        "nodata": -9999.0,
        "crs": "EPSG:32614",
        "transform": Affine(2.0, 0.0, 500000.0, 0.0, -2.0, 4100120.0),
    }
    with rasterio.open(d / "utm.tif", "w", **profile) as dst:
        dst.write(z.astype(np.float32), 1)
    profile.update(crs="EPSG:4326", transform=Affine(1e-4, 0.0, -97.52, 0.0, -1e-4, 33.22))
    with rasterio.open(d / "geo.tif", "w", **profile) as dst:
        dst.write(_relief(60, 80).astype(np.float32), 1)
    return d


def test_route_through_via_points_on_a_projected_geotiff(gis: Path, tmp_path: Path) -> None:
    dem = offroad.load_dem(gis / "utm.tif")
    via_xy = dem.cell_to_xy((8, 40))
    out, csv_path, png = tmp_path / "r.geojson", tmp_path / "r.csv", tmp_path / "r.png"
    p = run(
        "plan", gis / "utm.tif", "--start", "5,5", "--via-xy", f"{via_xy[0]},{via_xy[1]}",
        "--via", "50,40", "--goal", "55,75", "--planner", "optimal",
        "--out", out, "--csv", csv_path, "--plot", png, "--json",
        cwd=tmp_path,
    )  # fmt: skip
    assert p.returncode == 0, p.stderr
    doc = loads(p.stdout)
    jsonschema.validate(doc, routes.schema("plan"))
    assert doc["schema_version"] == "2.2" and doc["crs"] == "EPSG:32614"
    assert doc["waypoints"] == [[5, 5], [8, 40], [50, 40], [55, 75]]
    legs = doc["legs"]
    assert [(leg["from"], leg["to"]) for leg in legs] == [
        ([5, 5], [8, 40]),
        ([8, 40], [50, 40]),
        ([50, 40], [55, 75]),
    ]
    # Sums over the legs; the cells pass through every waypoint.
    assert sum(leg["length_m"] for leg in legs) == pytest.approx(
        doc["metrics"]["length_2d_m"], rel=0.2
    )
    cells = [tuple(c) for c in doc["path"]["cells"]]
    assert all(tuple(w) in cells for w in doc["waypoints"])
    assert len(cells) == sum(leg["cells"] for leg in legs) - 2
    # GeoJSON: the CRS, the route inside the bounds, the waypoints at cell centres.
    gj = loads(out.read_text())
    assert gj["crs"]["properties"]["name"] == "EPSG:32614"
    route, grid, *points = gj["features"]
    assert route["properties"]["role"] == "route" and grid["properties"]["role"] == "grid_path"
    coords = np.array(route["geometry"]["coordinates"])
    left, bottom, right, top = dem.bounds
    assert (left <= coords[:, 0]).all() and (coords[:, 0] <= right).all()
    assert (bottom <= coords[:, 1]).all() and (coords[:, 1] <= top).all()
    assert [q["properties"]["name"] for q in points] == [
        "start",
        "via point 1",
        "via point 2",
        "goal",
    ]
    np.testing.assert_array_equal(
        [q["geometry"]["coordinates"][:2] for q in points],
        dem.cell_to_xy(np.array(doc["waypoints"])),
    )
    assert points[1]["geometry"]["coordinates"][2] == pytest.approx(float(dem.elevation[8, 40]))
    assert len(route["properties"]["legs"]) == 3 and route["properties"]["config"] == doc["config"]
    # CSV: full precision, the very floats of the JSON document.
    rows = list(csv.DictReader(io.StringIO(csv_path.read_text())))
    smoothed = doc["path"]["smoothed"]
    assert [float(r["x"]) for r in rows] == smoothed["x"]
    assert [float(r["y"]) for r in rows] == smoothed["y"]
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_lonlat_via_on_a_geographic_geotiff_and_its_bounds(gis: Path, tmp_path: Path) -> None:
    dem = offroad.load_dem(gis / "geo.tif")
    lon, lat = dem.cell_to_xy((30, 40))
    base = (
        "plan",
        gis / "geo.tif",
        "--start",
        "3,3",
        "--goal",
        "56,76",
        "--rho-obs-m",
        "30",
        "--rho-und-m",
        "30",
    )
    p = run(*base, "--via-lonlat", f"{lon},{lat}", "--json", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    doc = loads(p.stdout)
    assert doc["waypoints"][1] == [30, 40] and "4326" in doc["crs"]
    # lat,lon given the wrong way round: exit 2, one line, bounds in lon/lat, the swap.
    q = run(*base, "--via-lonlat", f"{lat},{lon}", cwd=tmp_path)
    assert q.returncode == 2
    (line,) = q.stderr.strip().splitlines()
    assert line == (
        f"error: via point 1 --via-lonlat {lat},{lon} is outside the map: "
        "lon -97.52..-97.512, lat 33.214..33.22; "
        f"did you mean --via-lonlat {lon:.10g},{lat:.10g} (longitude first)?"
    )
    assert "clip" not in q.stderr and "Traceback" not in q.stderr


@pytest.mark.parametrize(
    ("extra", "line"),
    [
        (
            ["--goal", "60,10"],
            "error: goal --goal 60,10 is outside the map: rows 0..59, cols 0..79",
        ),
        (
            ["--goal-xy", "499999,4100000"],
            "error: goal --goal-xy 499999,4100000 is outside the map: "
            "x 500000..500160, y 4100000..4100120 (EPSG:32614)",
        ),
        (
            ["--goal", "10,10", "--via", "3,3", "--via-xy=-1,5"],
            "error: via point 2 --via-xy -1,5 is outside the map: "
            "x 500000..500160, y 4100000..4100120 (EPSG:32614)",
        ),
    ],
)
def test_out_of_map_points_are_usage_errors(
    gis: Path, tmp_path: Path, extra: list[str], line: str
) -> None:
    p = run("plan", gis / "utm.tif", "--start", "5,5", *extra, cwd=tmp_path)
    assert p.returncode == 2
    assert p.stderr.strip().splitlines() == [line]


def test_blocked_via_says_why_and_exits_1(gis: Path, tmp_path: Path) -> None:
    p = run(
        "plan",
        gis / "utm.tif",
        "--start",
        "5,5",
        "--via",
        "25,32",
        "--goal",
        "55,75",
        "--json",
        cwd=tmp_path,
    )
    assert p.returncode == 1
    doc = loads(p.stdout)
    jsonschema.validate(doc, routes.schema("plan"))
    assert doc["reason"] == "via_blocked"
    assert doc["error"] == "via point 1 (25, 32) is on an impassable cell: nodata (no elevation)"


def test_infeasible_route_warns_once_and_require_feasible_exits_3(
    gis: Path, tmp_path: Path
) -> None:
    """A right angle at a via point is a corner: curvature unbounded there, written
    as null in strict JSON; one warning line; --require-feasible exits 3."""
    args = ("plan", gis / "utm.tif", "--start", "5,5", "--via", "5,60", "--goal", "55,60", "--json")
    p = run(*args, "--out", tmp_path / "r.geojson", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    doc = loads(p.stdout)
    assert doc["feasible"] is False and None in doc["path"]["smoothed"]["curvature"]
    warnings = [ln for ln in p.stderr.splitlines() if "not feasible" in ln]
    assert len(warnings) == 1 and "1 at via points, where the legs meet at an angle" in warnings[0]
    assert len(warnings) == 1 and warnings[0].startswith(
        "warning: the smoothed route is not feasible"
    )
    q = run(*args, "--require-feasible", cwd=tmp_path)
    assert q.returncode == 3 and loads(q.stdout)["feasible"] is False
    r = run(*args, "--no-smooth", "--require-feasible", cwd=tmp_path)
    assert r.returncode == 0 and "not feasible" not in r.stderr


def test_layers_of_a_geotiff_keep_its_grid(gis: Path, tmp_path: Path) -> None:
    out = tmp_path / "layers"
    p = run("layers", gis / "utm.tif", "--out", out, cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    with rasterio.open(gis / "utm.tif") as src:
        crs, transform, nodata = src.crs, src.transform, src.read_masks(1) == 0
    for name in ("elevation", "slope_percent", "impassable"):
        with rasterio.open(out / f"{name}.tif") as lay:
            assert lay.crs == crs and lay.transform == transform and lay.shape == (60, 80)
            data = lay.read(1)
        if name == "impassable":
            assert (data[nodata] == 1).all()
        if name == "elevation":
            assert np.isnan(data[nodata]).all()


def test_npy_cell_size_from_the_command_line(tmp_path: Path) -> None:
    np.save(tmp_path / "z.npy", _relief(40, 40))
    args = ("plan", "z.npy", "--start", "0,0", "--goal", "0,30", "--no-smooth", "--json")
    one = run(*args, cwd=tmp_path)
    ten = run(*args, "--cell-size-m", "5", "--rho-und-m", "10", cwd=tmp_path)
    assert one.returncode == 0 and ten.returncode == 0, ten.stderr
    assert "assuming 1 m cells" in one.stderr and ten.stderr == ""
    assert loads(one.stdout)["legs"][0]["length_m"] == pytest.approx(30.0, abs=3.0)
    assert loads(ten.stdout)["legs"][0]["length_m"] == pytest.approx(150.0, abs=15.0)
    bad = run(*args, "--cell-size-m", "0", cwd=tmp_path)
    assert bad.returncode == 2 and "--cell-size-m" in bad.stderr


def test_plan_help_and_readme_list_every_option() -> None:
    from offroad.cli import build_parser

    parser = build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    plan = sub.choices["plan"]  # type: ignore[index]
    options = {o for a in plan._actions for o in a.option_strings if o.startswith("--")} - {
        "--help"
    }
    help_text = plan.format_help()
    titles = [g.title for g in plan._action_groups]
    for group in ("planner", "vehicle", "outputs", "terrain model"):
        assert group in titles
    assert any(t and t.startswith("start, goal and via points") for t in titles)
    section = README.read_text(encoding="utf-8").split("## Command line", 1)[1].split("\n## ", 1)[0]
    missing = sorted(o for o in options if not re.search(re.escape(o) + r"\b", section))
    assert missing == [], f"options not in the README's command-line section: {missing}"
    for new in ("--via", "--config", "--require-feasible", "--cell-size-m", "--rho-und-m"):
        assert new in help_text


def test_inflate_by_vehicle_flag_keeps_the_route_off_the_footprint(tmp_path):
    import json
    import subprocess
    import sys

    import offroad

    sc = offroad.scenarios.paper(50)
    common = ["--scenario", "paper-50", "--planner", "optimal", "--no-smooth", "--json"]
    runs = {}
    for flag in ([], ["--inflate-by-vehicle"]):
        p = subprocess.run(
            [sys.executable, "-m", "offroad", "plan", *common, "--vehicle-width-m", "3", *flag],
            capture_output=True,
            text=True,
            timeout=300,
        )
        assert p.returncode == 0, p.stderr
        runs[bool(flag)] = json.loads(p.stdout)
    mask = offroad.planning.inflated_mask(sc.terrain, offroad.Vehicle(width_m=3.0))
    cells = np.array(runs[True]["path"]["cells"])
    assert mask.any() and not mask[cells[:, 0], cells[:, 1]].any()
    plain = np.array(runs[False]["path"]["cells"])
    assert mask[plain[:, 0], plain[:, 1]].any()  # without the flag the route cuts the footprint
    # Avoiding more cells never makes the optimum cheaper.
    assert runs[True]["metrics"]["cost_j"] >= runs[False]["metrics"]["cost_j"]

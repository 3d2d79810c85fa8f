"""Vector obstacles (issue 13, item 2): polygons, lines (fences) and points (trees)
in a GeoPackage, a GeoJSON and a Shapefile, in other CRSs than the DEM, rasterized
onto the DEM grid with every touched cell blocked, buffers and point radii in
metres; and a CLI round trip with a reprojected land cover whose route avoids them."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import fiona
import numpy as np
import offroad
import pytest
import rasterio
from affine import Affine
from offroad.config import OBSTACLE_CODE, WATER_CODE
from rasterio.warp import transform as warp_transform

UTM = "EPSG:32614"
X0, Y0 = 600_000.0, 3_500_000.0  # top-left corner of the DEM; 2 m cells
ROWS, COLS = 50, 70
SCHEMA = {"geometry": "Unknown", "properties": {"kind": "str"}}


def _to(crs: str, points: list[tuple[float, float]]) -> list[tuple[float, float]]:
    """(dx, dy) offsets from the DEM's corner (metres, y down) in `crs`."""
    xs, ys = warp_transform(UTM, crs, [X0 + dx for dx, _ in points], [Y0 - dy for _, dy in points])
    return list(zip(xs, ys, strict=True))


def _features(crs: str) -> list[dict]:
    fence = {"type": "LineString", "coordinates": _to(crs, [(41.0, 5.0), (41.0, 61.0)])}
    (tree,) = _to(crs, [(81.0, 21.0)])
    square = _to(crs, [(101.0, 31.0), (109.0, 31.0), (109.0, 39.0), (101.0, 39.0), (101.0, 31.0)])
    return [
        {"geometry": fence, "properties": {"kind": "fence"}},
        {"geometry": {"type": "Point", "coordinates": tree}, "properties": {"kind": "tree"}},
        {"geometry": {"type": "Polygon", "coordinates": [square]}, "properties": {"kind": "house"}},
        {"geometry": None, "properties": {"kind": "nothing"}},
    ]


def _write_vector(path: Path, driver: str, crs: str, features: list[dict]) -> Path:
    with fiona.open(path, "w", driver=driver, crs=crs, schema=SCHEMA) as dst:
        for f in features:
            dst.write(f)
    return path


@pytest.fixture(scope="module")
def files(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    d = tmp_path_factory.mktemp("vector")
    yy, xx = np.mgrid[0:ROWS, 0:COLS].astype(float)
    z = 250.0 + 0.03 * xx + 0.01 * yy
    dem = d / "dem.tif"
    with rasterio.open(
        dem,
        "w",
        driver="GTiff",
        width=COLS,
        height=ROWS,
        count=1,
        dtype="float64",
        crs=UTM,
        transform=Affine(2.0, 0, X0, 0, -2.0, Y0),
    ) as dst:
        dst.write(z, 1)
    return {
        "dem": dem,
        "gpkg": _write_vector(d / "obstacles.gpkg", "GPKG", "EPSG:3857", _features("EPSG:3857")),
        "geojson": _write_vector(
            d / "obstacles.geojson", "GeoJSON", "EPSG:4326", _features("EPSG:4326")
        ),
    }


def _cells(mask: np.ndarray) -> set[tuple[int, int]]:
    return {(int(r), int(c)) for r, c in np.argwhere(mask)}


FENCE = {(r, 20) for r in range(2, 31)}  # x = 41 m is column 20; y = 5..61 m rows 2..30
TREE = {(10, 40)}  # (81, 21) is the centre of cell (10, 40); a 0.5 m disc stays inside
HOUSE = {(r, c) for r in range(15, 20) for c in range(50, 55)}


@pytest.mark.parametrize("kind", ["gpkg", "geojson"])
def test_touched_cells_are_set(files, kind) -> None:
    dem = offroad.load_dem(files["dem"])
    mask = offroad.rasterize_obstacles(dem, files[kind])
    assert mask.shape == dem.shape and mask.dtype == np.bool_
    assert _cells(mask) == FENCE | TREE | HOUSE
    # No radius: a point marks only the cell it lies in.
    assert _cells(offroad.rasterize_obstacles(dem, files[kind], point_radius_m=0.0)) == (
        FENCE | TREE | HOUSE
    )


def test_point_radius_draws_a_disc(files) -> None:
    dem = offroad.load_dem(files["dem"])
    r, c = next(iter(TREE))
    block = {(r + i, c + j) for i in (-1, 0, 1) for j in (-1, 0, 1)}
    corners = {(r + i, c + j) for i in (-1, 1) for j in (-1, 1)}
    # 1.2 m from the centre reaches the four side neighbours (1 m away) but not the
    # corners of the 3x3 block (sqrt(2) m); 1.5 m reaches them too.
    for radius, tree in ((1.2, block - corners), (1.5, block)):
        mask = offroad.rasterize_obstacles(dem, files["gpkg"], point_radius_m=radius)
        assert _cells(mask) == FENCE | tree | HOUSE, radius


def test_buffer_grows_the_mask_by_the_right_number_of_cells(files) -> None:
    dem = offroad.load_dem(files["dem"])
    house = offroad.rasterize_obstacles(dem, files["gpkg"], buffer_m=2.0)
    # 2 m (one cell) around the 5 x 5 block: 7 x 7 (its rounded corners still touch
    # the corner cells, 1.41 m from the square's corner).
    grown = {(r, c) for r in range(14, 21) for c in range(49, 56)}
    assert _cells(house[10:25, 45:60]) == {(r - 10, c - 45) for r, c in grown}
    wider = offroad.rasterize_obstacles(dem, files["gpkg"], buffer_m=4.0)
    # 4 m: 9 x 9 without its corner cells (4.24 m from the square's corner).
    block = {(r, c) for r in range(13, 22) for c in range(48, 57)}
    corners = {(13, 48), (13, 56), (21, 48), (21, 56)}
    assert _cells(wider[10:25, 45:60]) == {(r - 10, c - 45) for r, c in block - corners}
    # The fence grows by one cell on each side; the tree (0.5 m + 2 m) to a 5 x 5 disc.
    assert {c for r, c in _cells(house) if r == 15 and c < 30} == {19, 20, 21}
    tree = {(r, c) for r, c in _cells(house) if 5 <= r <= 15 and 35 <= c <= 45}
    r0, c0 = next(iter(TREE))
    assert {(r - r0, c - c0) for r, c in tree} == {
        (i, j)
        for i in range(-2, 3)
        for j in range(-2, 3)
        # cell (i, j)'s nearest point to the centre is (|i| - 0.5, |j| - 0.5) cells away
        if ((max(abs(i) - 0.5, 0)) ** 2 + (max(abs(j) - 0.5, 0)) ** 2) ** 0.5 * 2.0 <= 2.5
    }


def test_a_shapefile_of_lines(files, tmp_path) -> None:
    path = tmp_path / "fences.shp"
    fence = {"type": "LineString", "coordinates": _to(UTM, [(41.0, 5.0), (41.0, 61.0)])}
    with fiona.open(
        path,
        "w",
        driver="ESRI Shapefile",
        crs=UTM,
        schema={"geometry": "LineString", "properties": {}},
    ) as dst:
        dst.write({"geometry": fence, "properties": {}})
    dem = offroad.load_dem(files["dem"])
    assert _cells(offroad.rasterize_obstacles(dem, path)) == FENCE


def test_a_geographic_dem_buffers_in_metres(tmp_path) -> None:
    # ~2.4 x 2.8 m cells at 31.6 N; a point buffered by 10 m.
    (lon0,), (lat0,) = warp_transform(UTM, "EPSG:4326", [X0], [Y0])
    dem_path = tmp_path / "geo.tif"
    with rasterio.open(
        dem_path,
        "w",
        driver="GTiff",
        width=40,
        height=40,
        count=1,
        dtype="float64",
        crs="EPSG:4326",
        transform=Affine(2.5e-5, 0, lon0, 0, -2.5e-5, lat0),
    ) as dst:
        dst.write(np.zeros((40, 40)), 1)
    dem = offroad.load_dem(dem_path)
    centre = (lon0 + 20.5 * 2.5e-5, lat0 - 20.5 * 2.5e-5)  # centre of cell (20, 20)
    ((px, py),) = _to_utm([centre])
    path = _write_vector(
        tmp_path / "p.gpkg",
        "GPKG",
        UTM,
        [{"geometry": {"type": "Point", "coordinates": (px, py)}, "properties": {"kind": "x"}}],
    )
    mask = offroad.rasterize_obstacles(dem, path, buffer_m=10.0, point_radius_m=0.0)
    dx, dy = dem.cell_size_m
    # Every cell whose nearest point to the centre lies within 10 m is set, every other
    # one clear (1 % for the projection), on cells of 2.4 x 2.8 m: metres, not degrees.
    rr, cc = np.mgrid[0:40, 0:40]
    ex = np.maximum(np.abs(cc - 20) - 0.5, 0) * dx
    ey = np.maximum(np.abs(rr - 20) - 0.5, 0) * dy
    near = np.hypot(ex, ey)
    assert not mask[near > 10.1].any()
    assert mask[near < 9.9].all()


def _to_utm(points: list[tuple[float, float]]) -> list[tuple[float, float]]:
    xs, ys = warp_transform("EPSG:4326", UTM, [p[0] for p in points], [p[1] for p in points])
    return list(zip(xs, ys, strict=True))


def test_bad_inputs_are_clear_errors(files, tmp_path) -> None:
    dem = offroad.load_dem(files["dem"])
    with pytest.raises(offroad.InvalidParameterError, match="buffer_m must be"):
        offroad.rasterize_obstacles(dem, files["gpkg"], buffer_m=-1.0)
    with pytest.raises(offroad.InvalidParameterError, match="point_radius_m must be"):
        offroad.rasterize_obstacles(dem, files["gpkg"], point_radius_m=float("nan"))
    bad = tmp_path / "bad.geojson"
    bad.write_text("{not json", encoding="utf-8")
    with pytest.raises(offroad.InvalidInputError, match="not a readable vector file"):
        offroad.rasterize_obstacles(dem, bad)
    with pytest.raises(offroad.InvalidInputError, match="DEM has none"):
        offroad.rasterize_obstacles(offroad.Dem(np.zeros((5, 5))), files["gpkg"])


def _run(*args: object, cwd: Path, prelude: str = "") -> subprocess.CompletedProcess[str]:
    code = f"{prelude}import sys\nfrom offroad.cli import main\nsys.exit(main(sys.argv[1:]))\n"
    return subprocess.run(
        [sys.executable, "-c", code, *map(str, args)],
        capture_output=True,
        text=True,
        cwd=cwd,
        timeout=600,
    )


def test_without_the_extra_the_cli_names_it(files, tmp_path) -> None:
    r = _run(
        "layers",
        files["dem"],
        "--obstacles-vector",
        files["gpkg"],
        "--no-geotiff",
        "--out",
        tmp_path / "o",
        cwd=tmp_path,
        prelude="import sys\nsys.modules['fiona'] = None\n",
    )
    assert r.returncode == 2, r.stderr
    assert "Traceback" not in r.stderr
    (line,) = r.stderr.strip().splitlines()
    assert "pip install offroad[vector]" in line


def _cell_of(dem: offroad.Dem, x: float, y: float) -> tuple[int, int]:
    a, _, c, _, e, f = dem.transform
    return int((y - f) // e), int((x - c) // a)


def test_cli_round_trip_with_landcover_and_vector_obstacles(files, tmp_path) -> None:
    dem = offroad.load_dem(files["dem"])
    # Land cover in Web Mercator at 3 m: grassland, and a lake in the south-west.
    xs, ys = warp_transform(UTM, "EPSG:3857", [X0 - 10.0, X0 + 150.0], [Y0 + 10.0, Y0 - 110.0])
    w, h = int((xs[1] - xs[0]) / 3.0), int((ys[0] - ys[1]) / 3.0)
    lc = np.full((h, w), 30, dtype=np.uint8)
    lc[int(h * 0.7) :, : int(w * 0.3)] = 80
    lc_path = tmp_path / "lc.tif"
    with rasterio.open(
        lc_path,
        "w",
        driver="GTiff",
        width=w,
        height=h,
        count=1,
        dtype="uint8",
        crs="EPSG:3857",
        transform=Affine(3.0, 0, xs[0], 0, -3.0, ys[0]),
        nodata=0,
    ) as dst:
        dst.write(lc, 1)
    start, goal = (15, 5), (15, 35)  # either side of the fence (rows 2-30 of column 20)
    common = [
        "--landcover",
        lc_path,
        "--landcover-table",
        "worldcover",
        "--obstacles-vector",
        files["gpkg"],
        "--obstacles-vector",
        files["geojson"],
        "--obstacle-buffer-m",
        "1",
    ]
    route = tmp_path / "route.geojson"
    r = _run(
        "plan",
        files["dem"],
        *common,
        "--start",
        f"{start[0]},{start[1]}",
        "--goal",
        f"{goal[0]},{goal[1]}",
        "--out",
        route,
        cwd=tmp_path,
    )
    assert r.returncode == 0, r.stderr
    surface, blocked = offroad.landcover_layers(dem, lc_path, "worldcover")
    mask = offroad.rasterize_obstacles(dem, files["gpkg"], buffer_m=1.0)
    assert (surface == WATER_CODE).any() and not blocked.any()
    doc = json.loads(route.read_text(encoding="utf-8"))
    (grid,) = [f for f in doc["features"] if "cells" in f["properties"]]
    cells = [_cell_of(dem, *xy[:2]) for xy in grid["geometry"]["coordinates"]]
    assert len(cells) == grid["properties"]["cells"]
    assert cells[0] == start and cells[-1] == goal
    assert not any(mask[rc] or surface[rc] == WATER_CODE for rc in cells)
    # Around the fence, not through it: the straight line (row 15) is blocked, and the
    # route crosses column 20 beyond one of the fence's ends (rows 2-30, +1 m buffer).
    assert mask[2:31, 20].all()
    crossing = {r for r, c in cells if c == 20}
    assert crossing and all(r < 2 or r > 30 for r in crossing), crossing
    # The smoothed route, when feasible, crosses no obstacle cell either.
    (smooth,) = [f for f in doc["features"] if f["properties"].get("role") == "route"]
    if smooth["properties"]["feasible"]:
        assert not any(mask[_cell_of(dem, *xy[:2])] for xy in smooth["geometry"]["coordinates"])

    out = tmp_path / "layers"
    r = _run("layers", files["dem"], *common, "--out", out, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    for name in ("impassable", "surface"):
        with rasterio.open(out / f"{name}.tif") as src:
            assert src.crs == rasterio.crs.CRS.from_string(UTM)
            assert src.bounds == pytest.approx((X0, Y0 - 2.0 * ROWS, X0 + 2.0 * COLS, Y0), abs=1e-6)
            band = src.read(1)
        if name == "impassable":
            np.testing.assert_array_equal(band.astype(bool), mask | (surface == WATER_CODE))
        else:
            np.testing.assert_array_equal(band, surface)
    assert OBSTACLE_CODE not in surface

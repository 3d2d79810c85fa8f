"""Geographic DEMs in metres (issue #13): `load_dem(..., reproject="utm")` and
`--reproject` warp a DEM onto square metre cells of a projected CRS, so lengths are
metre-true on every row. Checked against the WGS84 geodesic (`pyproj.Geod`) at the
top and bottom rows of a DEM 10° tall, where the centre-latitude cell size is 7–9 %
off; the same routes on the unreprojected DEM are off by that much."""

from __future__ import annotations

import json
import math
import warnings
from pathlib import Path

import numpy as np
import offroad
import pytest
import rasterio
from offroad import InvalidInputError, Terrain, load_dem
from offroad.cli import main
from offroad.io import reproject_dem, utm_crs
from rasterio.transform import Affine

pyproj = pytest.importorskip("pyproj")
GEOD = pyproj.Geod(ellps="WGS84")
DEG = 30.0 / 3600.0  # 30″ cells


def _tall(tmp_path: Path, rows: int = 1200, cols: int = 240) -> Path:
    """A flat DEM of 30″ cells from 45° N down to 35° N, 10°–12° E."""
    path = tmp_path / "tall.tif"
    profile = {"driver": "GTiff", "height": rows, "width": cols, "count": 1}
    transform = Affine(DEG, 0.0, 10.0, 0.0, -DEG, 45.0)
    with rasterio.open(
        path, "w", **profile, dtype="float32", crs="EPSG:4326", transform=transform
    ) as dst:
        dst.write(np.zeros((rows, cols), dtype=np.float32), 1)
    return path


def _terrain(dem: offroad.Dem) -> Terrain:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", offroad.FitWarning)  # ρ and T do not fit 700 m cells
        return Terrain(dem)


def _geodesic_length_m(dem: offroad.Dem, cells: np.ndarray) -> float:
    """The WGS84 geodesic length of the polyline through the centres of `cells`."""
    xy = dem.cell_to_xy(cells)
    to_lonlat = pyproj.Transformer.from_crs(dem.crs, "EPSG:4326", always_xy=True)
    lon, lat = to_lonlat.transform(xy[:, 0], xy[:, 1])
    return float(GEOD.line_length(lon, lat))


def _east_west_route(terrain: Terrain, lat: float) -> offroad.PlanResult:
    """The optimal grid route between the points at 10.3° and 11.7° E on latitude `lat`."""
    dem = terrain.dem
    ends = [dem.xy_to_cell(offroad.io.lonlat_to_xy(dem, lon, lat)) for lon in (10.3, 11.7)]
    a, b = (tuple(int(v) for v in np.round(e)) for e in ends)
    return offroad.plan(terrain, a, b, "optimal", smooth=False)


def test_utm_zone_of_a_point() -> None:
    assert utm_crs(10.5, 45.0) == "EPSG:32632"
    assert utm_crs(-0.1, 51.5) == "EPSG:32630"
    assert utm_crs(151.2, -33.9) == "EPSG:32756"
    with pytest.raises(InvalidInputError, match="beyond UTM"):
        utm_crs(0.0, 85.0)
    with pytest.raises(InvalidInputError, match="not a longitude/latitude"):
        utm_crs(200.0, 0.0)


def test_reprojected_cells_are_metre_true_at_the_top_and_bottom_rows(tmp_path: Path) -> None:
    path = _tall(tmp_path)
    dem = load_dem(path, reproject="utm")
    assert dem.crs == "EPSG:32632"
    dx, dy = dem.cell_size_m
    assert dx == dy and dx == pytest.approx(30.0 / 3600.0 * 85_390, rel=2e-3)  # 30″ at 40° N
    rows = dem.shape[0]
    finite = np.isfinite(dem.elevation)
    for label, r in (("top", int(np.argmax(finite.any(axis=1)))), ("bottom", rows - 1)):
        while not finite[r].any():
            r -= 1
        c = int(np.flatnonzero(finite[r])[len(np.flatnonzero(finite[r])) // 2])
        # Ten cells east and ten cells north of that cell, in metres on the ellipsoid.
        east = _geodesic_length_m(dem, np.array([[r, c], [r, c + 10]], dtype=float))
        north = _geodesic_length_m(dem, np.array([[r, c], [r - 10, c]], dtype=float))
        assert east == pytest.approx(10 * dx, rel=5e-3), label
        assert north == pytest.approx(10 * dy, rel=5e-3), label
    # No warning: the reprojected DEM is what the warning asks for.
    with warnings.catch_warnings():
        warnings.simplefilter("error", offroad.GeographicScaleWarning)
        load_dem(path, reproject="EPSG:32632")


def test_route_lengths_are_geodesic_on_every_row_only_once_reprojected(tmp_path: Path) -> None:
    path = _tall(tmp_path)
    with pytest.warns(offroad.GeographicScaleWarning):
        raw = _terrain(load_dem(path))
    warped = _terrain(load_dem(path, reproject="utm"))
    for lat in (44.8, 35.2):  # near the top and the bottom rows
        route = _east_west_route(warped, lat)
        true_m = _geodesic_length_m(warped.dem, route.cells.astype(float))
        assert route.length_m == pytest.approx(true_m, rel=5e-3), lat
        # On the DEM as it came, one east-west size for all rows: 7–9 % off there.
        plain = _east_west_route(raw, lat)
        plain_true = _geodesic_length_m(raw.dem, plain.cells.astype(float))
        assert abs(plain.length_m / plain_true - 1.0) > 0.05, lat


def test_reproject_refusals(tmp_path: Path) -> None:
    np.save(tmp_path / "bare.npy", np.zeros((4, 4)))
    with pytest.raises(InvalidInputError, match=r"bare\.npy: reprojecting needs a georeferenced"):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", offroad.CellSizeWarning)
            load_dem(tmp_path / "bare.npy", reproject="utm")
    path = _tall(tmp_path, rows=24, cols=24)
    with pytest.raises(InvalidInputError, match="not a projected CRS"):
        load_dem(path, reproject="EPSG:4326")
    with pytest.raises(InvalidInputError, match="not a CRS"):
        reproject_dem(load_dem(path), "no-such-crs")


def test_cli_reproject_writes_the_route_in_the_new_crs(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = _tall(tmp_path, rows=240, cols=240)  # 45° to 43° N
    out = tmp_path / "r.geojson"
    code = main(
        [
            "plan",
            str(path),
            "--reproject",
            "utm",
            "--start-lonlat",
            "10.2,44.8",
            "--goal-lonlat",
            "11.8,43.2",
            "--no-smooth",
            "--json",
            "--out",
            str(out),
        ]
    )
    captured = capsys.readouterr()
    assert code == 0, captured.err
    assert "geographic DEM" not in captured.err  # no GeographicScaleWarning
    doc = json.loads(captured.out, parse_constant=_no_constant)
    assert doc["crs"] == "EPSG:32632"
    geo = json.loads(out.read_text())
    assert geo["crs"]["properties"]["name"] == "EPSG:32632"
    coords = np.array(geo["features"][0]["geometry"]["coordinates"])[:, :2]
    to_utm = pyproj.Transformer.from_crs("EPSG:4326", "EPSG:32632", always_xy=True)
    for end, (lon, lat) in ((coords[0], (10.2, 44.8)), (coords[-1], (11.8, 43.2))):
        # The route ends at the centre of the cell holding the point: within a cell.
        assert np.hypot(*(end - np.array(to_utm.transform(lon, lat)))) < 700.0
    # A scenario and a tiled build take no --reproject: exit 2, one line each.
    assert main(["plan", "--scenario", "paper-50", "--reproject", "utm"]) == 2
    assert "--reproject is for a georeferenced DEM file" in capsys.readouterr().err
    tiled = ["layers", str(path), "--tiled", "--reproject", "utm", "--out", str(tmp_path / "l.tif")]
    assert main(tiled) == 2
    assert "--tiled does not take --reproject" in capsys.readouterr().err
    assert not (tmp_path / "l.tif").exists()


def _no_constant(name: str) -> float:
    raise ValueError(f"non-strict JSON constant {name}")


def test_the_geodesic_check_itself() -> None:
    # One degree of latitude at 45° N: 111.13 km on WGS84 (metres_per_degree agrees).
    one = float(GEOD.line_length([10.0, 10.0], [44.5, 45.5]))
    assert one == pytest.approx(offroad.io.metres_per_degree(45.0)[1], rel=1e-4)
    assert math.isclose(one, 111_132, rel_tol=1e-3)

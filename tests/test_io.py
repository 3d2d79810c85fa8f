"""DEM I/O: .npy/.npz/.asc/GeoTIFF round trips, nodata, CRS handling, atomic writes, errors.

The GeoTIFF and .npy/.npz rows of the bad-input matrix (docs/errors.md) are tested here.
"""

from __future__ import annotations

import math
import warnings
from pathlib import Path

import numpy as np
import offroad
import pytest
import rasterio
from offroad import Dem, InvalidInputError, Terrain, TooLargeError, load_dem, write_geotiff
from offroad.io import metres_per_degree, read_asc, write_asc
from rasterio.errors import NotGeoreferencedWarning
from rasterio.transform import Affine

RNG = np.random.default_rng(7)
ELEV = RNG.normal(100.0, 5.0, size=(4, 6))


def _tif(path: Path, data: np.ndarray, transform: Affine, crs: str | None, **kw: object) -> Path:
    profile = {"driver": "GTiff", "height": data.shape[-2], "width": data.shape[-1]}
    count = 1 if data.ndim == 2 else data.shape[0]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", NotGeoreferencedWarning)  # identity transforms
        dst = rasterio.open(
            path,
            "w",
            **profile,
            count=count,
            dtype=data.dtype.name,
            crs=crs,
            transform=transform,
            **kw,
        )
    with dst:
        if data.ndim == 2:
            dst.write(data, 1)
        else:
            dst.write(data)
    return path


# ------------------------------------------------------------------ numpy formats


def test_npy_round_trip_is_one_metre_cells(tmp_path: Path) -> None:
    np.save(tmp_path / "a.npy", ELEV)
    with pytest.warns(offroad.CellSizeWarning, match=r"a\.npy: a \.npy array carries no cell size"):
        dem = load_dem(tmp_path / "a.npy")
    np.testing.assert_array_equal(dem.elevation, ELEV)
    assert (dem.cell_size_m, dem.origin, dem.crs) == ((1.0, 1.0), (0.0, 0.0), None)


def test_npz_with_metadata(tmp_path: Path) -> None:
    np.savez(
        tmp_path / "a.npz",
        elevation=ELEV,
        cell_size_m=np.array([2.0, 3.0]),
        origin=np.array([500.0, 4000.0]),
        crs=np.array("EPSG:32614"),
    )
    dem = load_dem(str(tmp_path / "a.npz"))
    np.testing.assert_array_equal(dem.elevation, ELEV)
    assert dem.cell_size_m == (2.0, 3.0)
    assert dem.origin == (500.0, 4000.0)
    assert dem.crs == "EPSG:32614"


def test_npz_takes_first_array_without_elevation_key(tmp_path: Path) -> None:
    np.savez(tmp_path / "b.npz", ELEV, cell_size_m=np.array(5.0))
    dem = load_dem(tmp_path / "b.npz")
    np.testing.assert_array_equal(dem.elevation, ELEV)
    assert dem.cell_size_m == (5.0, 5.0)


# ------------------------------------------------------------------ ESRI ASCII grid


def test_asc_round_trip_exact_with_nodata_and_non_square_cells(tmp_path: Path) -> None:
    elev = ELEV.copy()
    elev[1, 2] = np.nan
    dem = Dem(elev, cell_size_m=(2.5, 4.0), origin=(1000.0, 2000.0))
    write_asc(tmp_path / "g.asc", dem)
    back = load_dem(tmp_path / "g.asc")
    np.testing.assert_array_equal(back.elevation, elev)  # NaN positions equal too
    assert back.cell_size_m == (2.5, 4.0)
    assert back.origin == (1000.0, 2000.0)
    assert back.bounds == dem.bounds


def test_asc_hand_written_centre_keys(tmp_path: Path) -> None:
    text = (
        "NCOLS 3\nNROWS 2\nXLLCENTER 10.5\nYLLCENTER 20.5\nCELLSIZE 1\nNODATA_VALUE -1\n"
        "1 2 3\n4 -1 6\n"
    )
    (tmp_path / "c.asc").write_text(text)
    dem = load_dem(tmp_path / "c.asc")
    np.testing.assert_array_equal(dem.elevation, [[1, 2, 3], [4, np.nan, 6]])
    # Lower-left centre (10.5, 20.5) → lower-left corner (10, 20); 2 rows → top 22.
    assert dem.origin == (10.0, 22.0)
    assert dem.bounds == (10.0, 20.0, 13.0, 22.0)
    np.testing.assert_array_equal(dem.cell_to_xy((1, 0)), [10.5, 20.5])


def test_asc_dx_dy_keys(tmp_path: Path) -> None:
    text = "ncols 2\nnrows 2\nxllcorner 0\nyllcorner 0\ndx 2\ndy 3\n1 2\n3 4\n"
    (tmp_path / "d.asc").write_text(text)
    dem = read_asc(tmp_path / "d.asc")
    assert dem.cell_size_m == (2.0, 3.0)
    assert dem.origin == (0.0, 6.0)


HEADER = "ncols 2\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\n"


@pytest.mark.parametrize(
    ("text", "match"),
    [
        (HEADER + "1 2\n3\n", r"truncated ASCII grid: expected 2 × 2 = 4 values, found 3"),
        (HEADER + "1 2\n3 4 5\n", "corrupt ASCII grid: expected"),
        (HEADER + "1 2\n3 x4\n", "'x4' is not a number"),
        (HEADER, "found 0"),
        ("ncols 2\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 2 3 4", "lacks 'nrows'"),
        ("ncols 2\nnrows 2\nxllcorner 0\nyllcorner 0\n1 2 3 4", "lacks 'cellsize'"),
        ("ncols 2\nnrows 2\nyllcorner 0\ncellsize 1\n1 2 3 4", "one of xllcorner/xllcenter"),
        (HEADER.replace("ncols 2", "ncols 2.5"), "positive integers"),
        (HEADER.replace("ncols 2", "ncols two"), "non-numeric value 'two'"),
        (HEADER + "ncols 2\n1 2 3 4", "appears twice"),
        (HEADER.replace("cellsize", "colour"), "unknown ASCII grid header key 'colour'"),
        (HEADER + "dx 1\ndy 1\n1 2 3 4", "either 'cellsize' or 'dx'/'dy'"),
        (HEADER.replace("cellsize 1", "cellsize -1") + "1 2 3 4", "cell_size_m must be finite"),
        ("", "lacks 'ncols'"),
    ],
)
def test_asc_strict_errors_name_the_path(tmp_path: Path, text: str, match: str) -> None:
    p = tmp_path / "bad.asc"
    p.write_text(text)
    with pytest.raises(InvalidInputError, match=match) as info:
        load_dem(p)
    assert str(info.value).startswith(str(p))


def test_asc_binary_garbage(tmp_path: Path) -> None:
    p = tmp_path / "bin.asc"
    p.write_bytes(b"\xff\xfe\x00garbage")
    with pytest.raises(InvalidInputError, match="cannot read as an ASCII grid"):
        load_dem(p)


# ------------------------------------------------------------------ GeoTIFF


def test_geotiff_round_trip_keeps_crs_and_transform(tmp_path: Path) -> None:
    t = Affine(2.0, 0.0, 500000.0, 0.0, -3.0, 4100000.0)
    _tif(tmp_path / "a.tif", ELEV.astype(np.float32), t, "EPSG:32614")
    dem = load_dem(tmp_path / "a.tif")
    np.testing.assert_array_equal(dem.elevation, ELEV.astype(np.float32).astype(np.float64))
    assert dem.crs == "EPSG:32614"
    assert dem.cell_size_m == (2.0, 3.0)
    assert dem.transform == tuple(t)[:6]
    # Write a layer back and read it with rasterio directly.
    write_geotiff(tmp_path / "layer.tif", dem.elevation > 100.0, dem)
    with rasterio.open(tmp_path / "layer.tif") as src:
        assert src.crs.to_string() == "EPSG:32614"
        assert tuple(src.transform)[:6] == tuple(t)[:6]
        assert src.dtypes[0] == "uint8"
        np.testing.assert_array_equal(src.read(1), (dem.elevation > 100.0).astype(np.uint8))
    back = load_dem(tmp_path / "layer.tif")
    assert back.transform == dem.transform and back.crs == dem.crs


def test_geotiff_float_nodata_becomes_nan(tmp_path: Path) -> None:
    data = ELEV.copy()
    data[0, 0] = -9999.0
    _tif(tmp_path / "n.tif", data, Affine(1, 0, 0, 0, -1, 4), None, nodata=-9999.0)
    dem = load_dem(tmp_path / "n.tif")
    assert math.isnan(dem.elevation[0, 0])
    assert np.isnan(dem.elevation).sum() == 1
    assert dem.crs is None


def test_integer_raster_with_nodata(tmp_path: Path) -> None:
    data = np.array([[1, 2, 3], [4, 0, 6]], dtype=np.int16)
    _tif(tmp_path / "i.tif", data, Affine(10, 0, 0, 0, -10, 20), "EPSG:32633", nodata=0)
    dem = load_dem(tmp_path / "i.tif")
    assert dem.elevation.dtype == np.float64
    np.testing.assert_array_equal(dem.elevation, [[1, 2, 3], [4, np.nan, 6]])
    assert dem.cell_size_m == (10.0, 10.0)
    # nodata → NaN → impassable, and only there. (ρ_und = 8 m misses the 10 m neighbours.)
    with pytest.warns(offroad.FitWarning, match="rho_und_m"):
        impassable = Terrain(dem).impassable
    assert impassable[1, 1] and impassable.sum() == 1


def test_multiband_uses_band_one(tmp_path: Path) -> None:
    data = np.stack([ELEV, ELEV + 1000.0, ELEV - 1000.0])
    _tif(tmp_path / "m.tif", data, Affine(1, 0, 0, 0, -1, 0), None)
    np.testing.assert_array_equal(load_dem(tmp_path / "m.tif").elevation, ELEV)


def test_metres_per_degree_matches_wgs84_reference_values() -> None:
    lon0, lat0 = metres_per_degree(0.0)
    assert lon0 == pytest.approx(111_319.49, abs=0.01)  # a·π/180
    assert lat0 == pytest.approx(110_574.28, abs=0.01)
    lon45, lat45 = metres_per_degree(45.0)
    assert lon45 == pytest.approx(78_846.84, abs=0.01)
    assert lat45 == pytest.approx(111_131.78, abs=0.01)
    assert metres_per_degree(90.0)[0] == pytest.approx(0.0, abs=1e-9)


def test_geographic_crs_gets_metre_cells_and_keeps_degrees(tmp_path: Path) -> None:
    deg = 1.0 / 1200.0  # 3 arc-seconds
    t = Affine(deg, 0.0, 10.0, 0.0, -deg, 45.0 + 2 * deg)  # 4 rows: centre latitude 45°
    _tif(tmp_path / "g.tif", ELEV, t, "EPSG:4326")
    dem = load_dem(tmp_path / "g.tif")
    lon_m, lat_m = metres_per_degree(45.0)
    assert dem.cell_size_m == pytest.approx((deg * lon_m, deg * lat_m), rel=1e-12)
    assert dem.cell_size_m == pytest.approx((65.706, 92.610), abs=1e-3)
    assert dem.crs_cell_size == (deg, deg)
    assert dem.transform == pytest.approx(tuple(t)[:6], rel=1e-15)
    write_geotiff(tmp_path / "out.tif", dem.elevation, dem)
    with rasterio.open(tmp_path / "out.tif") as src:
        assert src.crs.is_geographic
        assert tuple(src.transform)[:6] == pytest.approx(tuple(t)[:6], rel=1e-15)


def test_a_tall_geographic_dem_warns_with_row_cell_sizes_true_to_the_geodesic(
    tmp_path: Path,
) -> None:
    # 30″ cells from 45° N to 35° N (1200 rows): the east-west cell size is taken at
    # 40° N, and is 8 % smaller at the top row and 7 % larger at the bottom row.
    pyproj = pytest.importorskip("pyproj")
    deg = 30.0 / 3600.0
    rows, cols = 1200, 3
    t = Affine(deg, 0.0, 10.0, 0.0, -deg, 45.0)
    _tif(tmp_path / "tall.tif", np.zeros((rows, cols)), t, "EPSG:4326")
    with pytest.warns(offroad.GeographicScaleWarning) as seen:
        dem = load_dem(tmp_path / "tall.tif")
    w = seen[0].message
    assert isinstance(w, offroad.GeographicScaleWarning)
    geod = pyproj.Geod(ellps="WGS84")

    def east_west_m(row: int) -> float:
        # The geodesic between two neighbouring cell centres of that row.
        lat = 45.0 - deg * (row + 0.5)
        return float(geod.inv(10.0 + deg / 2, lat, 10.0 + 1.5 * deg, lat)[2])

    assert w.top_m == pytest.approx(east_west_m(0), rel=5e-3)
    assert w.bottom_m == pytest.approx(east_west_m(rows - 1), rel=5e-3)
    assert w.centre_m == pytest.approx(dem.cell_size_m[0], rel=1e-12)
    assert w.worst == pytest.approx(abs(east_west_m(0) / dem.cell_size_m[0] - 1.0), rel=1e-2)
    assert 0.07 < w.worst < 0.09
    assert "gdalwarp -t_srs" in str(w) and "top row" in str(w)
    # The tiled reader (metadata only) says the same.
    from offroad.tiled.source import open_grid

    with pytest.warns(offroad.GeographicScaleWarning) as tiled:
        grid = open_grid(tmp_path / "tall.tif")
    assert grid.cell_size_m == pytest.approx(dem.cell_size_m, rel=1e-12)
    assert tiled[0].message.top_m == pytest.approx(w.top_m, rel=1e-12)  # type: ignore[union-attr]
    # A 0.2° tall one near 40° N: within 0.5 % at every row, no warning.
    small = Affine(deg, 0.0, 10.0, 0.0, -deg, 40.1)
    _tif(tmp_path / "small.tif", np.zeros((24, 3)), small, "EPSG:4326")
    with warnings.catch_warnings():
        warnings.simplefilter("error", offroad.GeographicScaleWarning)
        load_dem(tmp_path / "small.tif")


def test_geographic_crs_near_a_pole(tmp_path: Path) -> None:
    z = np.zeros((6, 6))
    deg = 1.0 / 1200.0  # 3 arc-seconds; rows centred on 89.9° N
    t = Affine(deg, 0.0, 0.0, 0.0, -deg, 89.9 + 3 * deg)
    _tif(tmp_path / "pole.tif", z, t, "EPSG:4326")
    # So near the pole 6 rows of 3″ change the east-west size by 2.5 %: it says so.
    with pytest.warns(offroad.GeographicScaleWarning):
        dem = load_dem(tmp_path / "pole.tif")
    lon_m, lat_m = metres_per_degree(89.9)
    assert dem.cell_size_m == pytest.approx((deg * lon_m, deg * lat_m), rel=1e-9)
    assert dem.cell_size_m[0] == pytest.approx(0.162, abs=1e-3)  # cos φ shrinks dx
    with pytest.warns(offroad.FitWarning) as seen:  # 93 m rows: ρ = 20 m and 8 m miss them
        assert Terrain(dem).shape == (6, 6)
    assert {w.message.parameter for w in seen} == {"rho_obs_m", "rho_und_m"}  # type: ignore[union-attr]
    # At 89.9999° N a degree of longitude is 0.19 m: dx = 0.16 mm, far below ρ = 20 m.
    t = Affine(deg, 0.0, 0.0, 0.0, -deg, 89.9999 + 3 * deg)
    _tif(tmp_path / "pole2.tif", z, t, "EPSG:4326")
    with pytest.raises(TooLargeError, match="potential radius"):
        with pytest.warns(offroad.GeographicScaleWarning):
            dem = load_dem(tmp_path / "pole2.tif")
        Terrain(dem)


def test_projected_feet_are_converted_to_metres(tmp_path: Path) -> None:
    # EPSG:2277: NAD83 / Texas Central (ftUS).
    _tif(tmp_path / "ft.tif", ELEV, Affine(10, 0, 0, 0, -10, 0), "EPSG:2277")
    dem = load_dem(tmp_path / "ft.tif")
    assert dem.cell_size_m == pytest.approx((3.048006096, 3.048006096), rel=1e-9)
    assert dem.crs_cell_size == (10.0, 10.0)


@pytest.mark.parametrize(
    ("transform", "match"),
    [
        (Affine.rotation(10.0) @ Affine.scale(1.0, -1.0), "rotated or sheared"),
        (Affine.shear(5.0, 0.0) @ Affine.scale(1.0, -1.0), "rotated or sheared"),
        (Affine(1, 0, 0, 0, 2, 0), "not north-up"),
        (Affine(-1, 0, 0, 0, -1, 0), "not north-up"),
    ],
)
def test_rotated_and_south_up_transforms_are_rejected(
    tmp_path: Path, transform: Affine, match: str
) -> None:
    _tif(tmp_path / "r.tif", ELEV, transform, "EPSG:32614")
    with pytest.raises(InvalidInputError, match=match):
        load_dem(tmp_path / "r.tif")


# ------------------------------------------------------------------ errors and atomicity


@pytest.mark.parametrize("name", ["missing.tif", "missing.npy", "missing.asc", "nodir/x.npz"])
def test_missing_file_names_the_path(tmp_path: Path, name: str) -> None:
    with pytest.raises(InvalidInputError, match="no such file") as info:
        load_dem(tmp_path / name)
    assert str(tmp_path / name) in str(info.value)


@pytest.mark.parametrize(
    ("name", "content", "match"),
    [
        ("x.tif", b"this is not a tiff", "not a readable raster"),
        ("x.tif", b"II*\x00 not a tiff", "not a readable raster"),  # a TIFF header, then junk
        ("x.txt", b"hello", "not a readable raster"),
        ("x.npy", b"\x93NUMPY garbage", "not a readable .npy"),
        ("x.npz", b"PK\x03\x04 broken zip", "not a readable .npz"),
    ],
    ids=["tif", "tif header only", "txt", "npy", "npz"],
)
def test_corrupt_files_raise(tmp_path: Path, name: str, content: bytes, match: str) -> None:
    p = tmp_path / name
    p.write_bytes(content)
    with pytest.raises(InvalidInputError, match=match) as info:
        load_dem(p)
    assert str(info.value).startswith(str(p))


def test_truncated_geotiff_raises(tmp_path: Path) -> None:
    _tif(tmp_path / "full.tif", RNG.normal(size=(64, 64)), Affine(1, 0, 0, 0, -1, 0), None)
    raw = (tmp_path / "full.tif").read_bytes()
    (tmp_path / "cut.tif").write_bytes(raw[: len(raw) // 3])
    with pytest.raises(InvalidInputError, match=r"cut\.tif"):
        load_dem(tmp_path / "cut.tif")


def test_npy_of_wrong_shape_names_the_path(tmp_path: Path) -> None:
    np.save(tmp_path / "v.npy", np.arange(5.0))
    with pytest.raises(InvalidInputError, match=r"v\.npy: elevation must be 2-D"):
        load_dem(tmp_path / "v.npy")


def test_write_geotiff_rejects_wrong_shape_and_leaves_no_file(tmp_path: Path) -> None:
    dem = Dem(ELEV)
    with pytest.raises(InvalidInputError, match="shape"):
        write_geotiff(tmp_path / "bad.tif", np.zeros((2, 2)), dem)
    with pytest.raises(InvalidInputError, match="type"):
        write_geotiff(tmp_path / "bad.tif", np.full(dem.shape, "a"), dem)
    assert list(tmp_path.iterdir()) == []


def test_failed_write_keeps_the_old_file_and_no_temp(tmp_path: Path) -> None:
    dem = Dem(ELEV, crs="EPSG:32614")
    target = write_geotiff(tmp_path / "keep.tif", ELEV, dem)
    before = target.read_bytes()
    bad = Dem(ELEV, crs="not a crs at all")
    with pytest.raises(InvalidInputError, match=r"keep\.tif"):
        write_geotiff(target, ELEV, bad)
    assert target.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["keep.tif"]


def test_write_geotiff_nodata_tag(tmp_path: Path) -> None:
    dem = Dem(ELEV)
    layer = ELEV.copy()
    layer[2, 2] = np.nan
    write_geotiff(tmp_path / "nan.tif", layer, dem, nodata=math.nan)
    back = load_dem(tmp_path / "nan.tif")
    assert np.isnan(back.elevation).sum() == 1 and math.isnan(back.elevation[2, 2])


# ------------------------------------------------------------------ a real DEM


def _paper_slope_percent(z: np.ndarray, dx: float, dy: float) -> np.ndarray:
    """D2 reference: 3×3 row/column differences over 6·dy and 6·dx, edges replicated."""
    p = np.pad(z, 1, mode="edge")
    fx = (p[:-2, 2:] + p[1:-1, 2:] + p[2:, 2:] - p[:-2, :-2] - p[1:-1, :-2] - p[2:, :-2]) / (6 * dx)
    fy = (p[:-2, :-2] + p[:-2, 1:-1] + p[:-2, 2:] - p[2:, :-2] - p[2:, 1:-1] - p[2:, 2:]) / (6 * dy)
    return 100.0 * np.hypot(fx, fy)


def test_jacksboro_dem_loads_with_metre_cells_and_builds_layers(tmp_path: Path) -> None:
    from matplotlib import cbook
    from offroad import LAYER_NAMES

    src = cbook.get_sample_data("jacksboro_fault_dem.npz")
    elevation = np.asarray(src["elevation"])  # int16 metres, row 0 north
    deg_x, deg_y = float(src["dx"]), float(src["dy"])  # 3 arc-seconds
    west = float(src["xmin"])
    north = max(float(src["ymin"]), float(src["ymax"]))
    assert deg_x == pytest.approx(3 / 3600) and elevation.shape == (344, 403)
    t = Affine(deg_x, 0.0, west, 0.0, -deg_y, north)
    path = _tif(tmp_path / "jacksboro.tif", elevation, t, "EPSG:4326")

    dem = load_dem(path)
    assert dem.crs == "EPSG:4326"
    # Centre latitude ≈ 36.59°: 3″ of longitude ≈ 74.5 m, 3″ of latitude ≈ 92.5 m.
    lat = north - deg_y * elevation.shape[0] / 2
    assert lat == pytest.approx(36.5896, abs=1e-4)
    dx, dy = dem.cell_size_m
    assert dx == pytest.approx(74.5, abs=0.3) and dy == pytest.approx(92.5, abs=0.3)
    # Independent spherical estimate (R = 6371 km) agrees to better than 0.5 %.
    sphere = math.radians(6_371_000.0) / 1200
    assert dx == pytest.approx(sphere * math.cos(math.radians(lat)), rel=5e-3)
    assert dy == pytest.approx(sphere, rel=5e-3)

    # The paper's T = 0.5 m and ρ = 8/20 m do not fit 75-93 m cells: each warns.
    with pytest.warns(offroad.FitWarning) as seen:
        terrain = Terrain(dem)
    assert {w.message.parameter for w in seen} == {  # type: ignore[union-attr]
        "undulation_threshold_m",
        "rho_obs_m",
        "rho_und_m",
    }
    for name in LAYER_NAMES:
        assert terrain.layer(name).shape == elevation.shape, name
    np.testing.assert_allclose(
        terrain.slope_percent, _paper_slope_percent(elevation.astype(float), dx, dy), rtol=1e-9
    )
    assert 5.0 < float(np.median(terrain.slope_percent)) < 40.0
    assert np.isfinite(terrain.potential).all()


def test_write_layers_writes_every_layer_georeferenced(tmp_path: Path) -> None:
    from offroad import LAYER_NAMES
    from offroad.io import write_layers

    z = RNG.normal(10.0, 1.0, size=(6, 7))
    z[0, 0] = np.nan  # nodata: NaN in the float layers must survive
    dem = Dem(z, cell_size_m=(2.0, 3.0), origin=(300.0, 600.0), crs="EPSG:32614")
    terrain = Terrain(dem)
    paths = write_layers(terrain, tmp_path / "layers")
    assert [p.name for p in paths] == [f"{n}.tif" for n in LAYER_NAMES]
    for name, p in zip(LAYER_NAMES, paths, strict=True):
        with rasterio.open(p) as src:
            assert src.crs.to_string() == "EPSG:32614"
            assert tuple(src.transform)[:6] == dem.transform
            data = src.read(1, masked=True).astype(np.float64).filled(np.nan)
        layer = terrain.layer(name)
        expected = layer.astype(np.float64)
        np.testing.assert_array_equal(data, expected, err_msg=name)
        if layer.dtype == np.bool_:
            assert src.dtypes[0] == "uint8"


def test_load_raster_like_checks_the_grid(tmp_path: Path) -> None:
    from offroad.io import load_raster_like

    t = Affine(2.0, 0.0, 500000.0, 0.0, -3.0, 4100000.0)
    dem = Dem(ELEV, cell_size_m=(2.0, 3.0), origin=(500000.0, 4100000.0), crs="EPSG:32614")
    codes = np.arange(24, dtype=np.uint8).reshape(4, 6) % 6
    codes[0, 0] = 255
    _tif(tmp_path / "s.tif", codes, t, "EPSG:32614", nodata=255)
    got = load_raster_like(tmp_path / "s.tif", dem, "surface")
    assert got.flags.writeable and math.isnan(got[0, 0])
    np.testing.assert_array_equal(got[codes != 255], codes[codes != 255])
    # A bare .npy of the right shape is accepted (no georeferencing to compare).
    np.save(tmp_path / "m.npy", np.ones((4, 6)))
    np.testing.assert_array_equal(load_raster_like(tmp_path / "m.npy", dem), np.ones((4, 6)))
    np.save(tmp_path / "small.npy", np.ones((3, 6)))
    with pytest.raises(InvalidInputError, match=r"the obstacles raster has shape \(3, 6\)"):
        load_raster_like(tmp_path / "small.npy", dem, "obstacles")
    _tif(tmp_path / "crs.tif", codes, t, "EPSG:32633")
    with pytest.raises(InvalidInputError, match="CRS EPSG:32633 differs"):
        load_raster_like(tmp_path / "crs.tif", dem, "surface")
    _tif(
        tmp_path / "shift.tif",
        codes,
        Affine(2.0, 0.0, 500010.0, 0.0, -3.0, 4100000.0),
        "EPSG:32614",
    )
    with pytest.raises(InvalidInputError, match="grid"):
        load_raster_like(tmp_path / "shift.tif", dem, "surface")

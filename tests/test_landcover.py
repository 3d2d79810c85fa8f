"""Land cover in any CRS (issue 13, item 2): a land-cover raster in EPSG:3857 at
another cell size is reprojected onto DEM grids in EPSG:32614 and EPSG:4326, and
every cell is checked against an independent nearest-cell lookup; the presets load
and map every documented code; unmapped codes are an error that lists them."""

from __future__ import annotations

import re
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import offroad
import pytest
import rasterio
from affine import Affine
from offroad import landcover
from offroad.config import OBSTACLE_CODE, WATER_CODE, CostParams
from rasterio.warp import transform as warp_transform

ROOT = Path(__file__).resolve().parents[1]
#: The WorldCover codes of the product's user manual, and NLCD's legend.
WORLDCOVER_CODES = [10, 20, 30, 40, 50, 60, 70, 80, 90, 95, 100]
NLCD_CODES = [11, 12, 21, 22, 23, 24, 31, 41, 42, 43, 51, 52, 71, 72, 73, 74, 81, 82, 90, 95]

UTM = "EPSG:32614"
X0, Y0 = 600_000.0, 3_500_000.0  # top-left corner of the UTM DEM (about 31.6 N, 98 W)


def _write(path: Path, array: np.ndarray, crs: str, transform: Affine, nodata=None) -> Path:
    with rasterio.open(
        path,
        "w",
        driver="GTiff",
        width=array.shape[1],
        height=array.shape[0],
        count=1,
        dtype=array.dtype,
        crs=crs,
        transform=transform,
        nodata=nodata,
    ) as dst:
        dst.write(array, 1)
    return path


@pytest.fixture(scope="module")
def files(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    d = tmp_path_factory.mktemp("landcover")
    rows, cols = 37, 43
    yy, xx = np.mgrid[0:rows, 0:cols].astype(float)
    z = 300.0 + 0.05 * xx + 0.02 * yy
    out = {
        "utm": _write(d / "dem_utm.tif", z, UTM, Affine(5.0, 0, X0, 0, -5.0, Y0)),
    }
    # The same area in EPSG:4326, 0.00005 degree cells (about 5.2 x 4.7 m).
    (lon0,), (lat0,) = warp_transform(UTM, "EPSG:4326", [X0], [Y0])
    out["geo"] = _write(d / "dem_geo.tif", z, "EPSG:4326", Affine(5e-5, 0, lon0, 0, -5e-5, lat0))
    # Land cover in Web Mercator, 7 m cells (about 6 m on the ground), a little larger
    # than the DEM on three sides and short of it in the east: DEM cells there are
    # outside its extent. Random WorldCover codes, and a block of nodata (0).
    xs, ys = warp_transform(UTM, "EPSG:3857", [X0 - 30.0, X0 + 170.0], [Y0 + 30.0, Y0 - 230.0])
    w = int((xs[1] - xs[0]) / 7.0)
    h = int((ys[0] - ys[1]) / 7.0)
    rng = np.random.default_rng(3)
    lc = rng.choice(np.array(WORLDCOVER_CODES, dtype=np.uint8), size=(h, w))
    lc[10:16, 12:20] = 0
    out["lc"] = _write(d / "lc_3857.tif", lc, "EPSG:3857", Affine(7.0, 0, xs[0], 0, -7.0, ys[0]), 0)
    return out


def _expected_codes(dem: offroad.Dem, lc_path: Path) -> tuple[np.ndarray, np.ndarray]:
    """The land-cover code of each DEM cell: its centre transformed into the
    land-cover CRS, then the land-cover cell that contains it (-1: nodata or outside),
    and the distance in land-cover cells from that centre to the nearest cell edge."""
    with rasterio.open(lc_path) as src:
        lc = src.read(1)
        inverse = ~src.transform
        crs, nodata = src.crs, src.nodata
    rows, cols = dem.shape
    a, _, c, _, e, f = dem.transform
    rr, cc = np.mgrid[0:rows, 0:cols]
    x = c + (cc + 0.5) * a
    y = f + (rr + 0.5) * e
    lx, ly = warp_transform(dem.crs, crs, x.ravel().tolist(), y.ravel().tolist())
    col_f, row_f = inverse @ (np.array(lx), np.array(ly))
    ci, ri = np.floor(col_f).astype(int), np.floor(row_f).astype(int)
    inside = (ri >= 0) & (ri < lc.shape[0]) & (ci >= 0) & (ci < lc.shape[1])
    code = np.full(ri.shape, -1)
    code[inside] = lc[ri[inside], ci[inside]]
    code[code == nodata] = -1
    margin = np.minimum.reduce([col_f - ci, ci + 1 - col_f, row_f - ri, ri + 1 - row_f])
    return code.reshape(dem.shape), margin.reshape(dem.shape)


@pytest.mark.parametrize("which", ["utm", "geo"])
def test_reprojected_classes_match_a_nearest_cell_lookup(files, which) -> None:
    dem = offroad.load_dem(files[which])
    table = landcover.read_table("worldcover")
    surface, obstacles = offroad.landcover_layers(dem, files["lc"], "worldcover")
    assert surface.shape == obstacles.shape == dem.shape
    assert surface.dtype == np.uint8 and obstacles.dtype == np.bool_
    code, margin = _expected_codes(dem, files["lc"])
    default = CostParams().default_surface
    expected = np.array([table.get(int(k), default) for k in code.ravel()], dtype=np.uint8)
    expected = expected.reshape(dem.shape)
    # A centre within 1e-6 of a land-cover cell edge is a tie either way.
    clear = margin > 1e-6
    assert clear.mean() > 0.99
    np.testing.assert_array_equal(surface[clear], expected[clear])
    np.testing.assert_array_equal(obstacles, surface == OBSTACLE_CODE)
    # The test map covers every case: each class, nodata and cells outside the raster.
    assert (code == -1).sum() > 20
    assert set(np.unique(code)) >= {-1, *WORLDCOVER_CODES}
    assert {WATER_CODE, OBSTACLE_CODE, default} <= set(np.unique(surface).tolist())


def test_landcover_cells_in_the_east_lie_outside_and_get_the_default(files) -> None:
    dem = offroad.load_dem(files["utm"])
    surface, _ = offroad.landcover_layers(dem, files["lc"], "worldcover")
    code, _ = _expected_codes(dem, files["lc"])
    east = code[:, -1]
    assert (east == -1).all()  # the raster stops short of the DEM's last column
    assert (surface[:, -1] == CostParams().default_surface).all()


def test_terrain_from_the_layers_blocks_water_and_impassable_classes(files) -> None:
    dem = offroad.load_dem(files["utm"])
    surface, obstacles = offroad.landcover_layers(dem, files["lc"], "worldcover")
    t = offroad.Terrain(dem, surface=surface, obstacles=obstacles)
    assert t.impassable[surface == WATER_CODE].all()
    assert t.impassable[obstacles].all()
    assert not t.impassable[(surface != WATER_CODE) & ~obstacles].any()


@pytest.mark.parametrize(
    ("name", "codes"), [("worldcover", WORLDCOVER_CODES), ("nlcd", NLCD_CODES)]
)
def test_presets_map_every_documented_code(name, codes) -> None:
    table = landcover.read_table(name)
    assert sorted(table) == codes
    names = CostParams().surface_names()
    assert set(table.values()) <= set(names)
    text = landcover.preset_path(name).read_text(encoding="utf-8")
    # Every line of the table carries a comment that justifies it.
    for code in codes:
        (line,) = [ln for ln in text.splitlines() if re.match(rf"{code} = ", ln)]
        assert "#" in line and len(line.split("#", 1)[1].strip()) > 5, line
    # The preset is what the file says.
    raw = tomllib.loads(text)["landcover"]
    water = [int(k) for k, v in raw.items() if v == "water"]
    assert [c for c, s in table.items() if s == WATER_CODE] == water


def test_the_presets_are_found_as_package_data() -> None:
    code = "import offroad.landcover as l\nprint(sorted(len(l.read_table(n)) for n in l.PRESETS))"
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd="/"
    )
    assert out.stdout.strip() == "[11, 20]"


def test_an_unmapped_code_is_an_error_listing_it(files, tmp_path) -> None:
    dem = offroad.load_dem(files["utm"])
    listed = r"code\(s\) \[10, 20, 30, 40, 50, 60, 70, 80, 90, 100\] are not in the class table"
    with pytest.raises(offroad.InvalidInputError, match=listed):
        offroad.landcover_layers(dem, files["lc"], {95: "dirt"})
    # The codes WorldCover lacks, listed: 12 and 200 are present, only 12 is unmapped.
    codes = np.full(dem.shape, 30)
    codes[0, 0], codes[1, 1] = 12, 200
    table = tmp_path / "t.toml"
    table.write_text('[landcover]\n30 = "dirt"\n200 = "water"\n', encoding="utf-8")
    with pytest.raises(offroad.InvalidInputError, match=r"code\(s\) \[12\] are not in"):
        offroad.landcover_layers(dem, codes, table)
    surface, _ = offroad.landcover_layers(dem, np.where(codes == 12, 30, codes), table)
    assert surface[1, 1] == WATER_CODE and surface[0, 0] == 4


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ('[landcover]\n30 = "mud"\n', r"code 30 maps to 'mud', not one of"),
        ('[landcover]\nforest = "dirt"\n', r"'forest' is not an integer land-cover code"),
        ('[classes]\n30 = "dirt"\n', r"unknown key\(s\) \['classes'\]"),
        ("[landcover]\n", r"empty"),
        ("[landcover\n", r"not a valid TOML file"),
    ],
)
def test_bad_tables_are_errors(tmp_path, text, message) -> None:
    path = tmp_path / "bad.toml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(offroad.InvalidInputError, match=message):
        landcover.read_table(path)


def test_an_unknown_preset_or_missing_file_is_an_error(tmp_path) -> None:
    with pytest.raises(offroad.InvalidInputError, match="cannot read the land-cover table"):
        landcover.read_table(tmp_path / "nope.toml")
    with pytest.raises(offroad.InvalidInputError, match="unknown land-cover preset"):
        landcover.preset_path("corine")


def test_an_aligned_array_must_have_the_dem_shape(files) -> None:
    dem = offroad.load_dem(files["utm"])
    with pytest.raises(offroad.InvalidInputError, match="shape"):
        offroad.landcover_layers(dem, np.zeros((3, 3)), "worldcover")
    with pytest.raises(offroad.InvalidInputError, match="integer class codes"):
        offroad.landcover_layers(dem, np.full(dem.shape, 30.5), "worldcover")


def test_a_dem_without_crs_refuses_a_georeferenced_landcover(files) -> None:
    dem = offroad.Dem(np.zeros((5, 5)))
    with pytest.raises(offroad.InvalidInputError, match="the DEM has no CRS"):
        offroad.landcover_layers(dem, files["lc"], "worldcover")


def test_cli_landcover_needs_a_table_and_no_surface(files, tmp_path) -> None:
    def run(*args: object) -> subprocess.CompletedProcess[str]:
        return subprocess.run(
            [sys.executable, "-m", "offroad", "layers", *map(str, args)],
            capture_output=True,
            text=True,
            cwd=tmp_path,
            timeout=600,
        )

    r = run(files["utm"], "--landcover", files["lc"], "--no-geotiff", "--out", tmp_path / "o")
    assert r.returncode == 2 and "--landcover needs --landcover-table" in r.stderr
    r = run(files["utm"], "--landcover", files["lc"], "--landcover-table", "nlcd")
    assert r.returncode == 2 and "not in the class table" in r.stderr
    assert "Traceback" not in r.stderr and len(r.stderr.strip().splitlines()) == 1

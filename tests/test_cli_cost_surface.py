"""`offroad cost-surface` (issue #13 item 1): GeoTIFFs with the DEM's CRS and
transform whose values equal the API's (`offroad.cost_surface`, `offroad.corridor`),
sources in the three coordinate forms, targets, and usage errors as one line with
exit 2."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import offroad
import pytest
import rasterio
from affine import Affine
from offroad.cli import main
from offroad.surface import STEPS_24

TRANSFORM = Affine(2.0, 0.0, 500000.0, 0.0, -2.0, 4100120.0)


@pytest.fixture(scope="module")
def dem_path(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """40 x 50 cells of 2 m in EPSG:32614, gentle relief, a nodata block."""
    d = tmp_path_factory.mktemp("cs")
    yy, xx = np.mgrid[0:40, 0:50].astype(float)
    z = 100.0 + 0.05 * xx + 1.5 * np.sin(xx / 7.0) * np.cos(yy / 9.0)
    z[15:25, 20:24] = -9999.0
    profile = dict(
        driver="GTiff", height=40, width=50, count=1, dtype="float32", nodata=-9999.0,
        crs="EPSG:32614", transform=TRANSFORM,
    )  # fmt: skip
    with rasterio.open(d / "dem.tif", "w", **profile) as dst:
        dst.write(z.astype(np.float32), 1)
    return d / "dem.tif"


def _read(path: Path):
    with rasterio.open(path) as ds:
        return ds.read(1), ds.crs, ds.transform, ds.nodata, ds.descriptions, ds.tags(1)


def test_outputs_are_georeferenced_and_equal_the_api(dem_path, tmp_path, capsys):
    x, y = 500000.0 + 2.0 * 40.5, 4100120.0 - 2.0 * 30.5  # the centre of cell (30, 40)
    rc = main(
        [
            "cost-surface", str(dem_path), "--from", "5,5", "--from-xy", f"{x},{y}", "--to", "35,10",
            "--out", str(tmp_path / "cost.tif"), "--direction", str(tmp_path / "dir.tif"),
            "--allocation", str(tmp_path / "alloc.tif"),
        ]
    )  # fmt: skip
    out, err = capsys.readouterr()
    assert rc == 0, err
    terrain = offroad.Terrain(offroad.load_dem(dem_path))
    want = offroad.cost_surface(terrain, [(5, 5), (30, 40)], targets=[(35, 10)])
    cost, crs, transform, nodata, desc, _ = _read(tmp_path / "cost.tif")
    assert crs == rasterio.crs.CRS.from_epsg(32614) and transform == TRANSFORM
    assert nodata == -1.0 and desc == ("cost_from_sources",)
    reached = np.isfinite(want.cost)
    np.testing.assert_array_equal(cost[reached], want.cost[reached])
    assert (cost[~reached] == -1.0).all()
    assert f"target 0 (35, 10): cost {float(want.cost[35, 10]):.10g}" in out
    direction, _, _, dnodata, _, tags = _read(tmp_path / "dir.tif")
    np.testing.assert_array_equal(direction, want.direction)
    assert want.steps == STEPS_24  # the default optimal_neighbourhood
    assert dnodata == 255 and tags["direction_steps_row_col"].startswith("0=(-1,0), 1=(-1,1)")
    alloc, _, _, anodata, _, _ = _read(tmp_path / "alloc.tif")
    np.testing.assert_array_equal(alloc, want.source_index)
    assert anodata == -1 and alloc[5, 5] == 0 and alloc[30, 40] == 1
    # Following the written directions from the target leads to a source.
    r, c = 35, 10
    while direction[r, c] != 255:
        dr, dc = want.steps[direction[r, c]]
        r, c = r + dr, c + dc
    assert (r, c) in ((5, 5), (30, 40))


def test_corridor_and_backward(dem_path, tmp_path, capsys):
    rc = main(
        [
            "cost-surface", str(dem_path), "--from", "3,3", "--corridor-to", "36,46", "--tolerance", "0.1",
            "--corridor", str(tmp_path / "corr.tif"), "--backward", "--out", str(tmp_path / "b.tif"),
        ]
    )  # fmt: skip
    assert rc == 0, capsys.readouterr()
    terrain = offroad.Terrain(offroad.load_dem(dem_path))
    mask, crs, transform, *_ = _read(tmp_path / "corr.tif")
    assert transform == TRANSFORM and crs.to_epsg() == 32614
    np.testing.assert_array_equal(
        mask.astype(bool), offroad.corridor(terrain, (3, 3), (36, 46), 0.1)
    )
    back, *_ = _read(tmp_path / "b.tif")
    want = offroad.cost_surface(terrain, (3, 3), backward=True).cost
    np.testing.assert_array_equal(back, np.where(np.isfinite(want), want, -1.0))


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--out", "x.tif"], "give at least one source"),
        (["--from", "1,1"], "nothing to write"),
        (["--from", "99,1", "--out", "x.tif"], "source 0 --from 99,1 is outside the map"),
        (["--from", "1,1", "--corridor", "c.tif"], "--corridor and --corridor-to go together"),
        (
            ["--from", "1,1", "--to-xy", "1,1", "--out", "x.tif"],
            "target 0 --to-xy 1,1 is outside the map",
        ),
        (["--from", "1,1", "--max-cost", "-3", "--out", "x.tif"], "--max-cost must be >= 0"),
        (
            ["--from", "1,1", "--tolerance", "-1", "--corridor-to", "3,3", "--corridor", "c.tif"],
            "--tolerance",
        ),
        (["--from", "18,21", "--out", "x.tif"], "impassable"),
    ],
)
def test_usage_errors_are_one_line_exit_2(dem_path, tmp_path, capsys, argv, message):
    argv = [a if not a.endswith(".tif") else str(tmp_path / a) for a in argv]
    rc = main(["cost-surface", str(dem_path), *argv])
    err = capsys.readouterr().err
    assert rc == 2 and message in err and err.count("\n") == 1, err
    assert not list(tmp_path.glob("*.tif")), "no output file on an error"

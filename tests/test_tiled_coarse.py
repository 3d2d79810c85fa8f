"""The corridor planner's coarse grid (`offroad.tiled.coarse`): the sums
`build_layers` saves beside the layers file give the same rates as reading the file
block by block and as a brute-force mean over an in-memory `Terrain`; a sidecar of
another build, of another factor or that does not read is ignored, never trusted."""

from __future__ import annotations

import os
import shutil
import warnings
from pathlib import Path

import numpy as np
import offroad
import pytest
import rasterio
from affine import Affine
from offroad.tiled import build_layers
from offroad.tiled.coarse import CoarseSums, coarse_grid, default_factor, sidecar_path
from offroad.tiled.layerfile import LayerFile
from offroad.tiled.plan import plan


def _dem(path: Path, rows: int, cols: int, seed: int) -> Path:
    """Hills with steep bumps and a nodata patch, projected CRS, 2 m x 1.5 m cells."""
    rng = np.random.default_rng(seed)
    yy, xx = np.mgrid[0:rows, 0:cols].astype(float)
    z = 30 + 5 * np.sin(xx / 17.0) * np.cos(yy / 11.0)
    for _ in range(5):
        cy, cx = rng.uniform(0, rows), rng.uniform(0, cols)
        z += rng.uniform(5, 15) * np.exp(-((yy - cy) ** 2 + (xx - cx) ** 2) / 40.0)
    z[10:16, 40:47] = -9999.0
    profile = dict(
        driver="GTiff", height=rows, width=cols, count=1, dtype="float32", nodata=-9999.0,
        crs="EPSG:32633", transform=Affine(2.0, 0.0, 500000.0, 0.0, -1.5, 4100000.0),
    )  # fmt: skip
    with rasterio.open(path, "w", **profile) as ds:
        ds.write(z.astype(np.float32), 1)
    return path


@pytest.fixture(scope="module")
def built(tmp_path_factory: pytest.TempPathFactory):
    d = tmp_path_factory.mktemp("tiled_coarse")
    dem = _dem(d / "dem.tif", 97, 131, 4)
    layers = d / "layers.tif"
    # Tiles of 40 cells: the coarse blocks (factor 2 here) straddle no tile edge, but
    # the read windows of the fallback are other windows again.
    out = build_layers(dem, layers, tile_px=40, progress=False)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", offroad.fit.FitWarning)
        terrain = offroad.Terrain(offroad.load_dem(dem))
    return out, terrain


def _brute(terrain: offroad.Terrain, f: int, risk_weight: float) -> tuple[np.ndarray, float]:
    """Per-block mean of surface_cost·sec θ + w·P over passable cells, loop by loop."""
    rows, cols = terrain.shape
    ok = ~terrain.impassable & np.isfinite(terrain.surface_cost) & np.isfinite(terrain.theta)
    rate = terrain.surface_cost / np.cos(terrain.theta) + risk_weight * terrain.potential
    out = np.full((-(-rows // f), -(-cols // f)), np.nan)
    for i in range(out.shape[0]):
        for j in range(out.shape[1]):
            block = (slice(i * f, (i + 1) * f), slice(j * f, (j + 1) * f))
            n_ok = int(ok[block].sum())
            if 2 * n_ok >= ok[block].size:
                out[i, j] = float(rate[block][ok[block]].sum()) / n_ok
    return out, float(terrain.surface_cost[ok].min())


def test_the_build_saves_sums_that_equal_the_file_read_and_a_brute_force(built) -> None:
    out, terrain = built
    assert out.coarse_path == sidecar_path(out.path) and out.coarse_path.is_file()
    with LayerFile(out.path) as lf:
        assert lf.build_id is not None and len(lf.build_id) == 32
        sums = CoarseSums.load(out.coarse_path, lf.build_id, lf.shape)
        assert sums is not None and sums.factor == default_factor(lf.shape) == 2
        for w in (0.0, offroad.PlanOptions().risk_weight, 0.7):
            saved = sums.coarse(w)
            read = coarse_grid(lf, sums.factor, w, threads=2)
            brute, least = _brute(terrain, sums.factor, w)
            for grid in (saved.rate, read.rate):
                np.testing.assert_array_equal(np.isnan(grid), np.isnan(brute))
                np.testing.assert_allclose(grid, brute, rtol=1e-12, equal_nan=True)
            assert saved.min_rate == read.min_rate == least
    # Some blocks are blocked (the nodata patch and the steep bumps), most are not.
    assert 0 < np.isnan(brute).sum() < brute.size // 2


def test_another_factor_is_read_and_equals_the_brute_force(built) -> None:
    out, terrain = built
    with LayerFile(out.path) as lf:
        read = coarse_grid(lf, 7, 0.3, threads=1)
    brute, _ = _brute(terrain, 7, 0.3)
    np.testing.assert_allclose(read.rate, brute, rtol=1e-12, equal_nan=True)


def test_a_foreign_or_broken_sidecar_is_ignored(built, tmp_path: Path) -> None:
    out, terrain = built
    layers = tmp_path / "layers.tif"
    shutil.copy(out.path, layers)
    side = sidecar_path(layers)
    a = tuple(map(int, np.argwhere(~terrain.impassable)[0]))
    b = tuple(map(int, np.argwhere(~terrain.impassable)[-1]))
    without = plan(layers, a, b, progress=False)  # no sidecar: the file is read...
    assert side.is_file()  # ...and its sums kept for the next query
    with LayerFile(layers) as lf:
        build_id, shape = lf.build_id, lf.shape
    shutil.copy(out.coarse_path, side)
    assert CoarseSums.load(side, build_id, shape) is not None
    with_sums = plan(layers, a, b, progress=False)
    assert with_sums.cost_j == pytest.approx(without.cost_j, rel=1e-12)
    np.testing.assert_array_equal(with_sums.cells, without.cells)
    # Another build's sums (same shape): not loaded.
    assert CoarseSums.load(side, "0" * 32, shape) is None
    assert CoarseSums.load(side, None, shape) is None
    assert CoarseSums.load(side, build_id, (shape[0] + 1, shape[1])) is None
    # A file that is not an npz, or lacks arrays: not loaded, and the plan still runs.
    side.write_bytes(b"not a zip")
    assert CoarseSums.load(side, build_id, shape) is None
    assert plan(layers, a, b, progress=False).cost_j == pytest.approx(without.cost_j, rel=1e-12)
    np.savez(side, build_id=np.array(build_id), shape=np.array(shape))
    assert CoarseSums.load(side, build_id, shape) is None


def test_sums_add_up_whatever_the_windows(built) -> None:
    """Adding the map in windows that cut blocks anywhere gives the same sums."""
    _, terrain = built
    f = 5
    whole = CoarseSums.empty(terrain.shape, f)
    args = (terrain.theta, terrain.impassable, terrain.surface_cost, terrain.potential)
    whole.add(0, 0, *args)
    parts = CoarseSums.empty(terrain.shape, f)
    rows, cols = terrain.shape
    for r0, r1 in ((0, 13), (13, 14), (14, rows)):
        for c0, c1 in ((0, 7), (7, 61), (61, cols)):
            parts.add(r0, c0, *(a[r0:r1, c0:c1] for a in args))
    np.testing.assert_array_equal(parts.passable, whole.passable)
    np.testing.assert_allclose(parts.rate_sum, whole.rate_sum, rtol=1e-12)
    assert parts.potential_sum is not None and whole.potential_sum is not None
    np.testing.assert_allclose(parts.potential_sum, whole.potential_sum, rtol=1e-12)
    assert parts.least == whole.least


def test_a_file_of_an_older_build_gets_sums_tied_to_its_size_and_time(built, tmp_path: Path):
    out, terrain = built
    layers = tmp_path / "old.tif"
    shutil.copy(out.path, layers)
    with rasterio.open(layers, "r+") as ds:
        ds.update_tags(offroad_build_id="")  # as a file written before the id existed
    with LayerFile(layers) as lf:
        assert lf.build_id is None and lf.identity.startswith("file:")
        identity, shape = lf.identity, lf.shape
    a = tuple(map(int, np.argwhere(~terrain.impassable)[0]))
    b = tuple(map(int, np.argwhere(~terrain.impassable)[-1]))
    first = plan(layers, a, b, progress=False)
    sums = CoarseSums.load(sidecar_path(layers), identity, shape)
    assert sums is not None
    brute, _ = _brute(terrain, sums.factor, offroad.PlanOptions().risk_weight)
    rate = sums.coarse(offroad.PlanOptions().risk_weight).rate
    np.testing.assert_allclose(rate, brute, rtol=1e-12, equal_nan=True)
    assert plan(layers, a, b, progress=False).cost_j == pytest.approx(first.cost_j, rel=1e-12)
    # The file changed (its time): the old sums no longer belong to it.
    st = layers.stat()
    os.utime(layers, ns=(st.st_atime_ns, st.st_mtime_ns + 10**9))
    with LayerFile(layers) as lf:
        assert CoarseSums.load(sidecar_path(layers), lf.identity, shape) is None

"""offroad.tiled.build_layers (issue 12, items 1, 2 and 4): the tiled layers equal
Terrain's on the whole DEM for every tile size, the file is what docs/tiled.md says,
a LocalCluster gives the threaded result, failures leave no file."""

from __future__ import annotations

import importlib
import io
import itertools
import subprocess
import sys
import warnings
from pathlib import Path

import dask
import numpy as np
import offroad
import offroad.tiled
import offroad.tiled.layers as tiled_layers
import offroad.tiled.run as run
import offroad.tiled.writer as tiled_writer
import pytest
import rasterio
from distributed import Client, LocalCluster
from offroad import LAYER_NAMES, CostParams, Terrain
from offroad.cli import main
from offroad.errors import InvalidInputError, InvalidParameterError, UnknownNameError
from offroad.tiled import Halo, build_layers, halo_cells
from offroad.tiled.sampling import rolling_resistance_at
from rasterio.transform import Affine

NODATA = -9999.0
CRS = "EPSG:32614"
TRANSFORM = Affine(1.0, 0.0, 500_000.0, 0.0, -1.0, 4_000_000.0)


def write_dem(path: Path, z: np.ndarray, transform: Affine = TRANSFORM, **profile) -> Path:
    """A one-band raster of ``z`` (NaN written as nodata) in EPSG:32614 by default."""
    options = {"driver": "GTiff", "dtype": "float64", "crs": CRS, "nodata": NODATA, **profile}
    rows, cols = z.shape
    with rasterio.open(
        path, "w", height=rows, width=cols, count=1, transform=transform, **options
    ) as dst:
        dst.write(np.where(np.isnan(z), NODATA, z), 1)
    return path


def varied_dem(rows: int = 97, cols: int = 131) -> np.ndarray:
    """Hills, a cliff (impassable by slope) reaching the east edge, a rough patch
    (undulating), nodata holes inside and on the north edge, a ramp on the south edge."""
    rng = np.random.default_rng(3)
    y, x = np.mgrid[0:rows, 0:cols].astype(float)
    z = 100.0 + 0.05 * x + 3.0 * np.sin(x / 9.0) * np.cos(y / 7.0)
    z[10:30, 60:] += 0.5 * x[10:30, 60:]
    z[50:75, 20:50] += rng.normal(0.0, 0.8, (25, 30))
    z[80:90, 100:125] = np.nan
    z[0:3, 0:40] = np.nan
    z[-4:, :] += 0.3 * y[-4:, :]
    return z


def options_full(shape: tuple[int, int]) -> dict:
    """Every optional input: surface classes (with water and obstacle codes), an obstacle
    mask, a seed, the horn slope, a water level."""
    rng = np.random.default_rng(11)
    surface = rng.integers(0, 6, shape).astype(np.uint8)
    surface[40:44, 5:90] = 6
    surface[60:62, 100:110] = 7
    obstacles = np.zeros(shape, dtype=bool)
    obstacles[20:23, 5:15] = True
    obstacles[shape[0] - 1, 70:80] = True
    params = CostParams(slope_method="horn", water_level_m=99.0)
    return {"surface": surface, "obstacles": obstacles, "seed": 7, "params": params}


@pytest.fixture(scope="module")
def dem_path(tmp_path_factory) -> Path:
    return write_dem(tmp_path_factory.mktemp("dem") / "dem.tif", varied_dem())


def reference(path: Path, **options) -> Terrain:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", offroad.FitWarning)
        return Terrain(offroad.load_dem(path), **options)


def assert_layers_equal(path: Path, ref: Terrain) -> None:
    """Every band of the layers file is ``ref``'s layer of its name: masks and codes
    identical, NaN (nodata) at the same cells, floats within 1e-9."""
    with rasterio.open(path) as src:
        bands = {
            n: src.read(i, masked=True).filled(np.nan) for i, n in enumerate(src.descriptions, 1)
        }
    assert tuple(bands) == LAYER_NAMES
    for name in LAYER_NAMES:
        got, want = bands[name], np.asarray(ref.layer(name))
        if want.dtype == np.bool_:
            assert set(np.unique(got)) <= {0.0, 1.0}, name
            assert np.array_equal(got == 1.0, want), name
        elif want.dtype == np.uint8:
            assert np.array_equal(got, want.astype(np.float64)), name
        else:
            assert np.array_equal(np.isnan(got), np.isnan(want)), name
            assert np.nanmax(np.abs(got - want), initial=0.0) <= 1e-9, name


@pytest.mark.parametrize("tile_px", [16, 23, 64, 200])
@pytest.mark.parametrize("variant", ["defaults", "full"])
def test_every_band_equals_terrain_on_the_whole_dem(
    dem_path: Path, tmp_path: Path, tile_px: int, variant: str
) -> None:
    options = {} if variant == "defaults" else options_full((97, 131))
    result = build_layers(dem_path, tmp_path / "layers.tif", tile_px=tile_px, **options)
    assert result.path == tmp_path / "layers.tif" and result.shape == (97, 131)
    ref = reference(dem_path, **options)
    assert_layers_equal(result.path, ref)
    assert np.isnan(ref.elevation[:3, :40]).all() and ref.impassable[:3, :40].all()
    for name in LAYER_NAMES:  # every layer of the test DEM varies (or the test proves little)
        values = np.asarray(ref.layer(name), dtype=np.float64)
        if not (name in ("surface", "slope_penalty") and variant == "defaults"):
            assert np.nanmin(values) < np.nanmax(values), name
    # Tiles below the halo are merged by dask: never smaller than it (one tile: the map).
    for axis, halo in zip(result.chunks, (result.halo.rows, result.halo.cols), strict=True):
        assert len(axis) == 1 or min(axis) >= halo
        if tile_px >= halo and len(axis) > 1:
            assert axis[0] == tile_px


def test_file_layout_georeferencing_tiling_and_compression(dem_path: Path, tmp_path: Path) -> None:
    result = build_layers(dem_path, tmp_path / "l.tif", tile_px=32, seed=3)
    assert result.chunks == ((32, 32, 33), (32, 32, 32, 35))
    with rasterio.open(tmp_path / "l.tif") as src, rasterio.open(dem_path) as dem:
        assert src.count == len(LAYER_NAMES) and src.descriptions == LAYER_NAMES
        assert set(src.dtypes) == {"float64"}
        assert src.crs == dem.crs and src.transform == dem.transform
        assert src.nodata == NODATA == dem.nodata
        assert src.profile["tiled"] and src.block_shapes[0] == (32, 32)
        assert src.compression == rasterio.enums.Compression.deflate
        assert src.interleaving == rasterio.enums.Interleaving.band
        tags = src.tags()
        assert tags["offroad_seed"] == "3" and tags["offroad_halo_cells"] == "21,21"
        assert tags["offroad_layers"] == ",".join(LAYER_NAMES)
        # Nodata elevation cells hold the DEM's nodata value, not NaN.
        raw = src.read(1)
        assert (raw == NODATA).any() and not np.isnan(raw).any()
    # Without nodata, or with one >= 0 (a 0 % slope would read as nodata): NaN.
    z = varied_dem()
    z[np.isnan(z)] = 5.0
    for nodata in (None, 0.0):
        path = write_dem(tmp_path / f"d{nodata}.tif", z, nodata=nodata)
        build_layers(path, tmp_path / "l.tif", tile_px=32)
        with rasterio.open(tmp_path / "l.tif") as src:
            assert np.isnan(src.nodata)
        assert_layers_equal(tmp_path / "l.tif", reference(path))


def test_halo_is_the_kernel_half_extent_plus_the_window() -> None:
    for cell, want in [((1.0, 1.0), (21, 21)), ((1.3, 0.7), (29, 16)), ((30.0, 30.0), (1, 1))]:
        assert halo_cells(cell, CostParams()) == Halo(*want)
        swapped = (CostParams(rho_obs_m=2.0, rho_und_m=40.0), CostParams(rho_obs_m=40.0))
        assert halo_cells(cell, swapped[0]) == halo_cells(cell, swapped[1])


@pytest.mark.parametrize("axis", ["rows", "cols"])
def test_the_halo_is_also_necessary(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, axis: str
) -> None:
    """rho_obs = 20.5 m on 1 m cells: halo 21. With tiles of 32 cells, a step between
    cells 51 and 52 makes cell 51 steep only through cell 52's elevation. Cell 51 is 20
    cells from the first tile's last cell (31), within 20.5 m: a halo of 20 cells sees
    cell 51 but not cell 52, so it misses that hazard's terms (about 1e-6 each)."""
    params = CostParams(rho_obs_m=20.5, rho_und_m=8.0)
    z = np.zeros((64, 64))
    z[(slice(52, None), slice(None)) if axis == "rows" else (slice(None), slice(52, None))] = 10.0
    path = write_dem(tmp_path / "cliff.tif", z)
    ref = reference(path, params=params)
    assert halo_cells((1.0, 1.0), params) == Halo(21, 21)
    build_layers(path, tmp_path / "ok.tif", tile_px=32, params=params)
    assert_layers_equal(tmp_path / "ok.tif", ref)
    true_halo = tiled_layers.halo_cells

    def short(cell, p):
        h = true_halo(cell, p)
        return Halo(h.rows - 1, h.cols) if axis == "rows" else Halo(h.rows, h.cols - 1)

    monkeypatch.setattr(tiled_layers, "halo_cells", short)
    build_layers(path, tmp_path / "short.tif", tile_px=32, params=params)
    with pytest.raises(AssertionError, match="potential"):
        assert_layers_equal(tmp_path / "short.tif", ref)


def test_tiles_with_no_finite_elevation(tmp_path: Path) -> None:
    """A nodata lake wider than a padded tile (tile 8, halo 6: 20 cells; the lake 80):
    such a tile is no DEM for the core, yet its layers are the whole map's."""
    rng = np.random.default_rng(5)
    z = 50.0 + 0.1 * np.arange(150.0)[None, :] + rng.normal(0.0, 0.3, (150, 150))
    z[30:110, 40:120] = np.nan
    path = write_dem(tmp_path / "lake.tif", z)
    params = CostParams(rho_obs_m=5.0, rho_und_m=3.0)
    assert halo_cells((1.0, 1.0), params) == Halo(6, 6)
    result = build_layers(path, tmp_path / "l.tif", tile_px=8, params=params)
    assert result.chunks[0][:3] == (8, 8, 8)
    assert_layers_equal(result.path, reference(path, params=params))


def test_non_square_cells_rasters_on_the_grid_cog_and_vrt(tmp_path: Path) -> None:
    shape = (97, 131)
    transform = Affine(1.3, 0.0, 0.0, 0.0, -0.7, 0.0)
    gtiff = write_dem(tmp_path / "ns.tif", varied_dem(), transform)
    cog = write_dem(tmp_path / "ns_cog.tif", varied_dem(), transform, driver="COG")
    vrt = tmp_path / "ns.vrt"
    vrt.write_text(
        f'<VRTDataset rasterXSize="{shape[1]}" rasterYSize="{shape[0]}">'
        f"<SRS>{CRS}</SRS><GeoTransform>0, 1.3, 0, 0, 0, -0.7</GeoTransform>"
        '<VRTRasterBand dataType="Float64" band="1">'
        f"<NoDataValue>{NODATA}</NoDataValue><SimpleSource>"
        '<SourceFilename relativeToVRT="1">ns.tif</SourceFilename><SourceBand>1</SourceBand>'
        "</SimpleSource></VRTRasterBand></VRTDataset>"
    )
    full = options_full(shape)
    surface, obstacles = tmp_path / "surface.tif", tmp_path / "obstacles.tif"
    write_dem(surface, full["surface"].astype(float), transform, dtype="uint8", nodata=None)
    write_dem(obstacles, full["obstacles"].astype(float), transform, dtype="uint8", nodata=None)
    params = CostParams(undulation_method="roughness", undulation_threshold_m=0.3)
    ref = reference(gtiff, surface=full["surface"], obstacles=full["obstacles"], params=params)
    for src in (gtiff, cog, vrt):
        build_layers(
            src, tmp_path / "l.tif", tile_px=24, surface=surface, obstacles=obstacles, params=params
        )
        assert_layers_equal(tmp_path / "l.tif", ref)


def test_a_geographic_dem_takes_the_whole_maps_centre_latitude(tmp_path: Path) -> None:
    transform = Affine(1e-5, 0.0, 10.0, 0.0, -1e-5, 46.0)
    path = write_dem(tmp_path / "geo.tif", varied_dem(), transform, crs="EPSG:4326")
    result = build_layers(path, tmp_path / "l.tif", tile_px=30)
    assert result.cell_size_m == offroad.load_dem(path).cell_size_m
    assert_layers_equal(result.path, reference(path))


def test_sampled_rolling_resistance_is_the_cores_bit_for_bit() -> None:
    rng = np.random.default_rng(2)
    z = rng.normal(size=(31, 47))
    surface = rng.integers(0, 8, z.shape).astype(np.uint8)
    for seed in (0, 7, 2**64 - 1):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", offroad.FitWarning)
            want = Terrain(z, surface=surface, seed=seed).rolling_resistance
        got = rolling_resistance_at(
            slice(4, 20), slice(9, 40), 47, surface[4:20, 9:40], CostParams(), seed
        )
        assert np.array_equal(got.view(np.uint64), want[4:20, 9:40].view(np.uint64))


def test_a_tiles_fit_warnings_are_not_the_maps(tmp_path: Path) -> None:
    """A rough patch makes a tile mostly undulating (its own Terrain warns) but not the
    map: the tiled build warns no more than Terrain on the whole DEM (nothing)."""
    rng = np.random.default_rng(9)
    z = np.zeros((60, 200))
    z[:, :40] = rng.normal(0.0, 0.8, (60, 40))
    path = write_dem(tmp_path / "rough.tif", z)
    params = CostParams(rho_obs_m=3.0, rho_und_m=3.0)
    assert halo_cells((1.0, 1.0), params) == Halo(4, 4)
    with pytest.warns(offroad.FitWarning, match="undulation_threshold_m"):
        Terrain(z[:20, :20], params=params)  # the first tile of 16 cells, padded
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        ref = Terrain(z, params=params)
        build_layers(path, tmp_path / "l.tif", tile_px=16, params=params)
    assert_layers_equal(tmp_path / "l.tif", ref)


@pytest.fixture
def cluster_client():
    """Two single-threaded workers in this process (no network, no dashboard)."""
    options = {"dashboard_address": None, "worker_dashboard_address": None}
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=False, **options) as cluster:
        with Client(cluster, set_as_default=False) as client:
            yield client


def test_a_local_cluster_gives_the_threaded_result(
    dem_path: Path, tmp_path: Path, cluster_client: Client
) -> None:
    options = options_full((97, 131))
    threaded = build_layers(dem_path, tmp_path / "threads.tif", tile_px=23, **options)
    distributed = build_layers(
        dem_path, tmp_path / "cluster.tif", tile_px=23, client=cluster_client, **options
    )
    assert distributed.chunks == threaded.chunks
    with rasterio.open(threaded.path) as a, rasterio.open(distributed.path) as b:
        assert a.profile == b.profile and a.descriptions == b.descriptions
        assert np.array_equal(a.read(), b.read())
    assert_layers_equal(distributed.path, reference(dem_path, **options))


@pytest.mark.parametrize("threads", [1, 2, 3, 16])
@pytest.mark.parametrize(
    "chunks",
    [
        ((23,), (23,)),
        ((23, 23, 23, 28), (23, 23, 23, 23, 39)),
        ((1024,) * 32, (1024,) * 32),
        ((1024,), (1024,) * 40),
        ((1024,) * 40, (1024,)),
        ((7,) * 5 + (12,), (9,) * 11),
    ],
)
def test_batches_cover_every_tile_exactly_once(
    chunks: tuple[tuple[int, ...], tuple[int, ...]], threads: int
) -> None:
    """The threaded build's batches partition the map into rectangles of whole tiles,
    row-major, each of TILES_PER_THREAD tiles per thread: at least that many (or the
    whole map), at most that many plus one row or column of tiles."""
    edges = [np.cumsum((0, *axis)) for axis in chunks]
    covered = np.zeros([len(axis) for axis in chunks], dtype=int)
    target = run.TILES_PER_THREAD * threads
    regions = run.batches(chunks, threads)
    sizes = []
    for region in regions:
        index = []
        for s, e in zip(region, edges, strict=True):
            assert s.start in e and s.stop in e and s.start < s.stop and s.step is None
            index.append(slice(int(np.searchsorted(e, s.start)), int(np.searchsorted(e, s.stop))))
        covered[tuple(index)] += 1
        rows, cols = (i.stop - i.start for i in index)
        assert rows * cols <= target + max(rows, cols)
        sizes.append(rows * cols)
    assert (covered == 1).all()
    assert regions == sorted(regions, key=lambda r: (r[0].start, r[1].start))
    assert sizes[0] >= min(target, covered.size)


def test_the_threaded_build_runs_batch_after_batch(
    dem_path: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """One thread, tiles of 16 cells (halo 6): batches of up to 3 x 3 tiles, each its own
    computation; the file equals that of one batch (the whole map at once) bit for bit,
    and Terrain's on the whole DEM."""
    params = CostParams(rho_obs_m=5.0, rho_und_m=3.0)
    regions: list[tuple[slice, slice]] = []
    store = run.da.store

    def counted(*args, **kwargs):
        regions.append(kwargs["regions"])
        return store(*args, **kwargs)

    monkeypatch.setattr(run.da, "store", counted)
    with dask.config.set(num_workers=1):
        assert run.local_threads() == 1
        batched = build_layers(dem_path, tmp_path / "batched.tif", tile_px=16, params=params)
        assert batched.tiles >= 6 * 8 and batched.chunks[0][:5] == (16,) * 5
        assert regions == run.batches(batched.chunks, 1) and len(regions) >= 6
        monkeypatch.setattr(run, "TILES_PER_THREAD", 10**6)
        whole = build_layers(dem_path, tmp_path / "whole.tif", tile_px=16, params=params)
    assert regions[-1] == (slice(0, 97), slice(0, 131))
    with rasterio.open(batched.path) as a, rasterio.open(whole.path) as b:
        assert np.array_equal(a.read(), b.read(), equal_nan=True)
    assert_layers_equal(batched.path, reference(dem_path, params=params))


class FakeTty(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_progress_only_on_a_terminal(
    dem_path: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, cluster_client: Client
) -> None:
    quiet = io.StringIO()
    monkeypatch.setattr(sys, "stderr", quiet)
    build_layers(dem_path, tmp_path / "a.tif", tile_px=64)
    build_layers(dem_path, tmp_path / "a.tif", tile_px=64, client=cluster_client)
    assert quiet.getvalue() == ""
    tty = FakeTty()
    monkeypatch.setattr(sys, "stderr", tty)
    build_layers(dem_path, tmp_path / "b.tif", tile_px=64, progress=False)
    assert tty.getvalue() == ""
    build_layers(dem_path, tmp_path / "b.tif", tile_px=64)
    assert tty.getvalue().endswith("100% 6/6 tiles\n")
    tty.seek(0)
    tty.truncate()
    build_layers(dem_path, tmp_path / "c.tif", tile_px=64, client=cluster_client)
    assert tty.getvalue().endswith("100% 6/6 tiles\n")


def _interrupt_on_call(n: int, func):
    """``func`` that raises KeyboardInterrupt (Ctrl-C) on its ``n``-th call."""
    calls = itertools.count(1)

    def wrapped(*args, **kwargs):
        if next(calls) == n:
            raise KeyboardInterrupt
        return func(*args, **kwargs)

    return wrapped


@pytest.mark.parametrize("where", ["tile", "write", "write-distributed"])
def test_an_interrupted_build_leaves_no_output(
    dem_path: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, where: str, request
) -> None:
    out = tmp_path / "layers.tif"
    out.write_bytes(b"the previous run's file")
    client = None
    if where == "tile":
        monkeypatch.setattr(
            tiled_layers, "tile_layers", _interrupt_on_call(3, tiled_layers.tile_layers)
        )
    else:
        setitem = tiled_writer.LayerWriter.__setitem__
        monkeypatch.setattr(tiled_writer.LayerWriter, "__setitem__", _interrupt_on_call(2, setitem))
        if where == "write-distributed":
            client = request.getfixturevalue("cluster_client")
    with pytest.raises(KeyboardInterrupt):
        build_layers(dem_path, out, tile_px=23, client=client)
    assert out.read_bytes() == b"the previous run's file"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["layers.tif"]


def refuses(exc: type[Exception], match: str, *args, **kwargs) -> None:
    with pytest.raises(exc, match=match):
        build_layers(*args, **kwargs)


def test_bad_input_raises_typed_errors(dem_path: Path, tmp_path: Path) -> None:
    out = tmp_path / "l.tif"
    refuses(InvalidInputError, "no such file", tmp_path / "missing.tif", out)
    for bad in (0, -3, 2.5, "16", True, None):
        refuses(InvalidParameterError, "tile_px", dem_path, out, tile_px=bad)
    refuses(InvalidInputError, "overwrite the input", dem_path, dem_path)
    detour = dem_path.parent / ".." / dem_path.parent.name / dem_path.name
    refuses(InvalidInputError, "overwrite the input", dem_path, detour)
    refuses(InvalidInputError, "is a directory", dem_path, tmp_path)
    refuses(UnknownNameError, "rho_obs_m", dem_path, out, rho_obs_m=3.0)
    refuses(InvalidInputError, "CostParams", dem_path, out, params={"rho_obs_m": 3.0})
    refuses(InvalidInputError, "seed", dem_path, out, seed=-1)
    refuses(InvalidInputError, "Client", dem_path, out, client="tcp://127.0.0.1:8786")
    refuses(InvalidInputError, "shape", dem_path, out, obstacles=np.zeros((3, 3), dtype=bool))
    refuses(InvalidInputError, "integer surface", dem_path, out, surface=np.full((97, 131), 2.5))
    nan = write_dem(tmp_path / "nan.tif", np.full((40, 40), np.nan))
    refuses(InvalidInputError, "all NaN", nan, out, tile_px=16)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["nan.tif"]
    with pytest.raises(InvalidInputError, match="cannot connect"):
        offroad.tiled.connect("tcp://127.0.0.1:9", timeout_s=0.5)


def test_without_dask_the_import_says_how_to_install_it(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    for name in [m for m in sys.modules if m == "offroad.tiled" or m.startswith("offroad.tiled.")]:
        monkeypatch.delitem(sys.modules, name)
    monkeypatch.setitem(sys.modules, "dask", None)
    monkeypatch.setitem(sys.modules, "dask.array", None)
    with pytest.raises(ImportError, match=r"pip install offroad\[dask\]"):
        importlib.import_module("offroad.tiled")
    monkeypatch.delattr(offroad, "tiled")
    assert main(["layers", "whatever.tif", "--tiled"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "pip install offroad[dask]" in err[0], err
    # And in a fresh interpreter: the core (the CLI too) imports and runs without dask.
    code = """if True:
        import sys
        sys.modules.update({"dask": None, "dask.array": None, "distributed": None})
        import offroad, offroad.cli, offroad.io
        offroad.Terrain(offroad.Dem([[0.0, 1.0], [2.0, 3.0]]))
        try:
            import offroad.tiled
        except ImportError as exc:
            print(exc)"""
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert run.returncode == 0 and "pip install offroad[dask]" in run.stdout, run.stderr


def test_cli_tiled_layers(dem_path: Path, tmp_path: Path, capsys, cluster_client: Client) -> None:
    out = tmp_path / "cli.tif"
    args = ["layers", str(dem_path), "--tiled", "--out", str(out), "--tile-px", "40"]
    assert main([*args, "--seed", "5", "--rho-obs-m", "12", "--quiet"]) == 0
    printed = capsys.readouterr()
    assert f"wrote {out} (12 bands)" in printed.out and printed.err == ""
    assert_layers_equal(out, reference(dem_path, seed=5, params=CostParams(rho_obs_m=12.0)))
    address = cluster_client.scheduler.address
    assert main([*args, "--scheduler", address, "--quiet"]) == 0
    assert f"on {address}" in capsys.readouterr().out
    assert_layers_equal(out, reference(dem_path))


@pytest.mark.parametrize(
    ("extra", "needle"),
    [
        (["--tile-px", "0"], "tile_px must be an integer >= 1"),
        (["--no-geotiff"], "--tiled does not take --no-geotiff"),
        (["--surface", "missing.tif"], "missing.tif: no such file"),
    ],
)
def test_cli_tiled_errors_are_one_line(dem_path: Path, tmp_path: Path, capsys, extra, needle):
    out = tmp_path / "cli.tif"
    assert main(["layers", str(dem_path), "--tiled", "--out", str(out), *extra]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and needle in err[0], err
    assert not out.exists()
    assert main(["layers", str(dem_path), "--tile-px", "16", "--out", str(tmp_path)]) == 2
    assert "--tile-px is for --tiled" in capsys.readouterr().err
    assert main(["layers", "--scenario", "paper-50", "--tiled"]) == 2
    assert "--scenario" in capsys.readouterr().err

"""Settings that do not fit the cell size warn (offroad.fit), and so do bare arrays read
as 1 m cells; the paper scenarios and DEMs that fit stay silent."""

from __future__ import annotations

import math
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import offroad
import pytest
from offroad import CostParams, Dem, FitWarning, Terrain
from offroad.fit import MIN_CELLS, misfits, nice_ceil


def _silent(build):
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        out = build()
    assert [str(w.message) for w in seen] == []
    return out


def _params(t: Terrain) -> set[str]:
    return {w.parameter for w in misfits(t)}


@pytest.mark.parametrize("size", [50, 100, 200])
def test_paper_scenarios_do_not_warn(size: int) -> None:
    sc = _silent(lambda: offroad.scenarios.paper(size))
    assert misfits(sc.terrain) == []


def test_radii_must_reach_the_neighbouring_cells() -> None:
    flat = np.zeros((20, 20))
    # 10 m cells: ρ_obs = 20 m reaches the diagonal (14.1 m), ρ_und = 8 m no neighbour.
    with pytest.warns(FitWarning) as seen:
        t = Terrain(Dem(flat, cell_size_m=10.0))
    (w,) = [x.message for x in seen]
    assert isinstance(w, FitWarning) and (w.parameter, w.suggested) == ("rho_und_m", 20.0)
    assert "reaches no neighbouring cell" in str(w) and "use CostParams(rho_und_m=20)" in str(w)
    assert w.cli_text().endswith("use --rho-und-m 20") and "CostParams" not in w.cli_text()
    # 15 m cells: ρ_obs = 20 m reaches the orthogonal neighbours, not the 21.2 m diagonal.
    with pytest.warns(FitWarning) as seen:
        t = Terrain(Dem(flat, cell_size_m=15.0))
    assert "rho_obs_m = 20 m reaches only some of the 8" in str(seen[0].message)
    assert _params(t) == {"rho_obs_m", "rho_und_m"}
    assert {w.suggested for w in misfits(t)} == {30.0}
    # The suggested values fit: no warning with them.
    fitted = CostParams(rho_obs_m=30.0, rho_und_m=30.0)
    _silent(lambda: Terrain(Dem(flat, cell_size_m=15.0), params=fitted))
    # Exactly the diagonal reaches it (d ≤ ρ, Eq. 8): no warning.
    _silent(lambda: Terrain(Dem(flat, cell_size_m=(3.0, 4.0)), params=CostParams(rho_und_m=5.0)))
    with pytest.warns(FitWarning, match="rho_und_m"):
        Terrain(Dem(flat, cell_size_m=(3.0, 4.0)), params=CostParams(rho_und_m=4.99))


def test_the_threshold_must_not_make_most_cells_undulating() -> None:
    rng = np.random.default_rng(1)
    z = rng.normal(0.0, 0.6, (40, 40))  # 1 m cells, bumps of ±0.6 m: most σ > 0.5 m
    with pytest.warns(FitWarning, match="undulation_threshold_m = 0.5 m marks") as seen:
        t = Terrain(Dem(z))
    passable = ~t.impassable
    assert t.undulating[passable].mean() > 0.5
    (w,) = [x.message for x in seen if x.message.parameter == "undulation_threshold_m"]  # type: ignore[union-attr]
    assert isinstance(w, FitWarning)
    assert w.suggested == nice_ceil(float(np.quantile(t.sigma[passable], 0.9)))
    # With the suggested threshold about one cell in ten is undulating, and it is quiet.
    t2 = _silent(lambda: Terrain(Dem(z), params=CostParams(undulation_threshold_m=w.suggested)))
    assert 0.05 < t2.undulating[~t2.impassable].mean() <= 0.1


def test_small_maps_are_not_judged() -> None:
    rng = np.random.default_rng(1)
    side = math.isqrt(MIN_CELLS - 1)
    _silent(lambda: Terrain(Dem(rng.normal(0.0, 0.6, (side, side)))))


def test_sigma_on_coarse_cells_marks_slopes_undulating() -> None:
    """σ of a plane of gradient g on d-metre cells is g·d·√(2/3) (hand-checked against
    the layer); on 5 m cells a 30 % slope is "undulating" by σ but not by roughness."""
    d, g = 5.0, 0.3
    _, xx = np.mgrid[0:30, 0:30].astype(float)
    z = g * d * xx
    with pytest.warns(FitWarning) as seen:
        t = Terrain(Dem(z, cell_size_m=d))
    assert t.sigma[10, 10] == pytest.approx(g * d * math.sqrt(2.0 / 3.0), rel=1e-12)
    assert t.roughness[10, 10] == pytest.approx(0.0, abs=1e-9)
    found = {x.message.parameter: x.message for x in seen}  # type: ignore[union-attr]
    assert found["undulation_method"].suggested == "roughness"
    assert "only for being slopes" in str(found["undulation_method"])
    assert found["undulation_method"].cli_text().endswith("use --undulation-method roughness")
    # roughness fits: the plane is not undulating at all.
    t2 = _silent(
        lambda: Terrain(Dem(z, cell_size_m=d), params=CostParams(undulation_method="roughness"))
    )
    assert not t2.undulating.any()


def test_npy_without_a_cell_size_warns(tmp_path: Path) -> None:
    z = np.random.default_rng(0).random((12, 12))
    np.save(tmp_path / "z.npy", z)
    with pytest.warns(offroad.CellSizeWarning, match="assuming 1 m cells") as seen:
        dem = offroad.load_dem(tmp_path / "z.npy")
    assert dem.cell_size_m == (1.0, 1.0)
    assert "--cell-size-m" in seen[0].message.cli_text()  # type: ignore[union-attr]
    dem = _silent(lambda: offroad.load_dem(tmp_path / "z.npy", cell_size_m=10.0))
    assert dem.cell_size_m == (10.0, 10.0)
    np.testing.assert_array_equal(dem.elevation, z)
    dem = _silent(lambda: offroad.load_dem(tmp_path / "z.npy", cell_size_m=(2.0, 3.0)))
    assert dem.cell_size_m == (2.0, 3.0)
    # A .npz without cell_size_m warns too; with one it is read, and a different given
    # cell size is an error.
    np.savez(tmp_path / "a.npz", elevation=z)
    with pytest.warns(offroad.CellSizeWarning, match="without cell_size_m"):
        offroad.load_dem(tmp_path / "a.npz")
    np.savez(tmp_path / "b.npz", elevation=z, cell_size_m=np.array(5.0))
    assert _silent(lambda: offroad.load_dem(tmp_path / "b.npz", cell_size_m=5.0)).cell_size_m == (
        5.0,
        5.0,
    )
    with pytest.raises(offroad.InvalidInputError, match="carries its own"):
        offroad.load_dem(tmp_path / "b.npz", cell_size_m=4.0)
    with pytest.raises(offroad.InvalidInputError, match="must be finite and positive"):
        offroad.load_dem(tmp_path / "z.npy", cell_size_m=-1.0)


def test_georeferenced_rasters_keep_their_cell_size(tmp_path: Path) -> None:
    dem = Dem(np.zeros((12, 12)), cell_size_m=2.0, origin=(500000.0, 4100000.0), crs="EPSG:32614")
    offroad.write_geotiff(tmp_path / "d.tif", dem.elevation, dem)
    assert _silent(lambda: offroad.load_dem(tmp_path / "d.tif")).cell_size_m == (2.0, 2.0)
    with pytest.raises(offroad.InvalidInputError, match=r"d\.tif: a cell size was given"):
        offroad.load_dem(tmp_path / "d.tif", cell_size_m=3.0)


def _cli(*args: object, cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "offroad", *map(str, args)],
        capture_output=True,
        text=True,
        cwd=cwd,
        timeout=600,
    )


def test_cli_prints_each_warning_as_one_line_with_the_option(tmp_path: Path) -> None:
    z = np.random.default_rng(0).random((30, 30))
    np.save(tmp_path / "z.npy", z)
    p = _cli("plan", "z.npy", "--start", "2,2", "--goal", "27,27", "--no-smooth", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    lines = p.stderr.strip().splitlines()
    assert lines == [
        "warning: z.npy: a .npy array carries no cell size; assuming 1 m cells "
        "(give --cell-size-m to say what they are)"
    ]
    p = _cli(
        "plan",
        "z.npy",
        "--cell-size-m",
        "10",
        "--start",
        "2,2",
        "--goal",
        "27,27",
        "--no-smooth",
        cwd=tmp_path,
    )
    assert p.returncode == 0, p.stderr
    (line,) = p.stderr.strip().splitlines()
    assert line.startswith("warning: --rho-und-m = 8 m reaches no neighbouring cell")
    assert line.endswith("use --rho-und-m 20") and "=" not in line.split("use")[-1]
    assert "length 3" in p.stdout  # 10 m cells: the 25-cell diagonal is some 350 m long
    q = _cli(
        "plan",
        "z.npy",
        "--cell-size-m",
        "10",
        "--rho-und-m",
        "20",
        "--start",
        "2,2",
        "--goal",
        "27,27",
        "--no-smooth",
        cwd=tmp_path,
    )
    assert q.returncode == 0 and q.stderr == "", q.stderr

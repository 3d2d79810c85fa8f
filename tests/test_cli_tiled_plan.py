"""`offroad plan` on maps larger than memory (issue #12 item 4): a layers file of
`offroad layers --tiled` is planned tile by tile and said so on stderr; a DEM over
`--memory-gb` gets its layers built tile by tile first; a DEM too large for the
machine is a one-line usage error pointing to `--tiled`; the outputs (GeoJSON in the
file's CRS, CSV, strict JSON) hold the route whose J equals the in-memory `optimal`'s."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import offroad
import pytest
import rasterio
from affine import Affine
from offroad.cli import main, tiled_plan
from offroad.tiled import build_layers


def _reject(constant: str) -> None:
    raise ValueError(f"non-strict JSON constant {constant}")


@pytest.fixture(scope="module")
def files(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    d = tmp_path_factory.mktemp("cli_tiled")
    n = 300
    yy, xx = np.mgrid[0:n, 0:n].astype(float)
    z = 30 + 6 * np.sin(xx / 19.0) * np.cos(yy / 13.0) + 0.03 * yy
    profile = dict(
        driver="GTiff", height=n, width=n, count=1, dtype="float32", nodata=-9999.0,
        crs="EPSG:32614", transform=Affine(2.0, 0.0, 500000.0, 0.0, -2.0, 4100320.0),
    )  # fmt: skip
    with rasterio.open(d / "dem.tif", "w", **profile) as ds:
        ds.write(z.astype(np.float32), 1)
    build_layers(d / "dem.tif", d / "layers.tif", tile_px=64, progress=False)
    return d / "dem.tif", d / "layers.tif"


def _optimal_j(dem: Path, a, b) -> float:
    t = offroad.Terrain(offroad.load_dem(dem))
    return offroad.plan(t, a, b, "optimal").cost_j


def test_a_layers_file_is_planned_tile_by_tile(files, tmp_path, capsys):
    dem, layers = files
    out, table = tmp_path / "route.geojson", tmp_path / "route.csv"
    rc = main(
        [
            "plan", str(layers), "--start", "3,4", "--goal-xy", "500301,4100021", "--planner", "optimal",
            "--out", str(out), "--csv", str(table), "--json",
        ]
    )  # fmt: skip
    printed, err = capsys.readouterr()
    assert rc == 0, err
    assert "a tiled layers file: planning tile by tile (exact" in err
    doc = json.loads(printed, parse_constant=_reject)
    goal = (149, 150)  # x = 500000 + 2·150.5, y = 4100320 - 2·149.5
    assert doc["cells"][0] == [3, 4] and doc["cells"][-1] == list(goal)
    assert doc["cost_j"] == pytest.approx(_optimal_j(dem, (3, 4), goal), rel=1e-9)
    assert doc["gap_bound"] == pytest.approx(0.0, abs=1e-9) and doc["crs"] == "EPSG:32614"
    gj = json.loads(out.read_text(), parse_constant=_reject)
    line = gj["features"][0]["geometry"]["coordinates"]
    assert gj["crs"]["properties"]["name"] == "EPSG:32614"
    assert line[0] == [500000 + 2 * 4.5, 4100320 - 2 * 3.5] and len(line) == len(doc["cells"])
    rows = list(csv.DictReader(table.read_text().splitlines()))
    assert len(rows) == len(doc["cells"]) and float(rows[-1]["x"]) == line[-1][0]


def test_a_dem_over_the_budget_gets_tiled_layers_first(files, tmp_path, capsys):
    dem, _ = files
    rc = main(
        ["plan", str(dem), "--start", "3,4", "--goal", "150,152", "--memory-gb", "0.006", "--json"]
    )
    printed, err = capsys.readouterr()
    assert rc == 0, err
    assert "over --memory-gb 0.006: building its layers tile by tile" in err
    doc = json.loads(printed, parse_constant=_reject)
    assert doc["planner"] == "tiled-corridor"
    j_star = _optimal_j(dem, (3, 4), (150, 152))
    assert j_star * (1 - 1e-9) <= doc["cost_j"] <= 1.02 * j_star
    assert doc["lower_bound"] <= j_star


def test_too_large_for_the_machine_is_a_usage_error(files, monkeypatch, capsys):
    dem, _ = files
    monkeypatch.setattr(tiled_plan, "_machine_bytes", lambda: 1 << 20)
    rc = main(["plan", str(dem), "--start", "3,4", "--goal", "150,152"])
    err = capsys.readouterr().err
    assert rc == 2 and err.count("\n") == 1
    assert "this machine has 0.0 GB" in err and "--tiled" in err and "--memory-gb" in err


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--via", "50,50"], "via points are not supported tile by tile"),
        (["--plot", "x.png"], "--plot needs the in-memory terrain"),
        (["--smooth"], "--smooth needs the in-memory terrain"),
        (["--memory-gb", "-1"], "--memory-gb must be a number > 0"),
        (["--goal", "500,5"], "goal --goal 500,5 is outside the map"),
    ],
)
def test_tiled_usage_errors(files, capsys, extra, message):
    _, layers = files
    argv = ["plan", str(layers), "--start", "3,4", *extra]
    if "--goal" not in extra:
        argv += ["--goal", "150,152"]
    rc = main(argv)
    err = capsys.readouterr().err
    assert rc == 2 and message in err, err

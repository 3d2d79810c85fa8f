"""Configuration files (--config vehicle.toml) and the effective configuration."""

from __future__ import annotations

import dataclasses
import json
import subprocess
import sys
from pathlib import Path

import offroad
import pytest
from offroad import CostParams, PlanOptions, Vehicle, configfile
from offroad.configfile import TABLES, effective_config, parse, to_toml


def _reject(constant: str) -> None:
    raise ValueError(f"non-strict JSON constant {constant}")


def test_tables_are_the_dataclass_fields() -> None:
    """Keys come from the dataclasses' fields: a field added to one is a key at once."""
    assert set(TABLES["cost"]) == {f.name for f in dataclasses.fields(CostParams)} | {"seed"}
    assert set(TABLES["vehicle"]) == {f.name for f in dataclasses.fields(Vehicle)}
    assert set(TABLES["plan"]) == {f.name for f in dataclasses.fields(PlanOptions)} | {
        "smooth",
        "smoother",
    }


def test_every_field_can_be_set() -> None:
    """A file setting every field (to a non-default value where there is an obvious
    one) builds dataclasses equal to those built directly."""
    vehicle = Vehicle(width_m=2.6, wheelbase_m=3.1, max_steering_deg=30.0)
    params = CostParams(rho_obs_m=25.0, water_level_m=1.5, undulation_method="roughness")
    opts = PlanOptions(planner="optimal", risk_weight=0.5, max_time_ms=900.0)
    fake = offroad.PlanResult(
        "optimal",
        *([None] * 15),
        options=opts,  # type: ignore[arg-type]
    )
    doc = effective_config(params, 11, vehicle, fake, smooth=False, smoother="g2")
    cfg = parse(to_toml(doc))
    assert cfg.cost_params() == params and cfg.vehicle() == vehicle
    assert PlanOptions(**cfg.plan) == opts
    assert (cfg.seed, cfg.smooth, cfg.smoother) == (11, False, "g2")
    # Every field is written (None ones are left out of the TOML).
    for table, cls in (("cost", CostParams), ("vehicle", Vehicle), ("plan", PlanOptions)):
        assert {f.name for f in dataclasses.fields(cls)} <= set(doc[table]), table


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        (
            "[vehicle]\nwidht_m = 2.0\n",
            "unknown key 'widht_m' in [vehicle]; known: max_curvature_per_m",
        ),
        ("[cost]\nrho = 2.0\n", "unknown key 'rho' in [cost]; known: c, default_surface"),
        ("[plan]\nsmoothing = true\n", "unknown key 'smoothing' in [plan]; known: alpha"),
        (
            "[vehicles]\nwidth_m = 2.0\n",
            "unknown table [vehicles]; known: [cost], [vehicle], [plan]",
        ),
        ("[vehicle]\nwidth_m = -1.0\n", "[vehicle] width_m"),
        ('[plan]\nplanner = "dijkstra"\n', "[plan] unknown planner 'dijkstra'"),
        ('[plan]\nsmoother = "spline"\n', "[plan] smoother must be one of bezier, g2"),
        ("[cost]\nseed = -3\n", "[cost] seed must be an integer >= 0"),
        (
            '[cost]\n[[cost.surfaces]]\nname = "x"\ncode = 0\nfr = 1\n',
            "unknown key 'fr' in [[cost.surfaces]] #1",
        ),
        ("[cost\n", "not a valid TOML file"),
    ],
)
def test_bad_files_name_the_key(text: str, needle: str) -> None:
    with pytest.raises(offroad.InvalidInputError) as err:
        parse(text, "v.toml")
    assert str(err.value).startswith("v.toml: ") and needle in str(err.value), str(err.value)


def test_surfaces_are_tables() -> None:
    cfg = parse(
        "[cost]\ndefault_surface = 0\n"
        '[[cost.surfaces]]\nname = "grass"\ncode = 0\nfr_min = 0.05\nfr_max = 0.1\nk0 = 30.0\n'
    )
    (s,) = cfg.cost_params().surfaces
    assert s == offroad.SurfaceClass("grass", 0, 0.05, 0.1, 30.0)
    # The default surface must be one of them: the core's own rule, named with the file.
    with pytest.raises(offroad.InvalidInputError, match="default_surface 3 is not a code"):
        parse(
            '[[cost.surfaces]]\nname = "grass"\ncode = 0\nfr_min = 0.05\nfr_max = 0.1\nk0 = 30.0\n'
        )


def _run(*args: object, cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "offroad", *map(str, args)],
        capture_output=True,
        text=True,
        cwd=cwd,
        timeout=600,
    )


def test_cli_config_options_override_and_reproduce(tmp_path: Path) -> None:
    (tmp_path / "v.toml").write_text(
        "[cost]\nrho_und_m = 6.0\nseed = 4\n[vehicle]\nwidth_m = 1.5\n"
        '[plan]\nplanner = "optimal"\nsmoother = "g2"\nrisk_weight = 0.25\n',
        encoding="utf-8",
    )
    base = ("plan", "--scenario", "paper-50", "--config", "v.toml", "--json")
    p = _run(*base, cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    doc = json.loads(p.stdout, parse_constant=_reject)
    cfg = doc["config"]
    assert doc["planner"] == "optimal" == cfg["plan"]["planner"]
    assert (cfg["cost"]["rho_und_m"], cfg["cost"]["seed"], cfg["vehicle"]["width_m"]) == (
        6.0,
        4,
        1.5,
    )
    assert (cfg["plan"]["smoother"], cfg["plan"]["risk_weight"], cfg["plan"]["smooth"]) == (
        "g2",
        0.25,
        True,
    )
    assert cfg["cost"]["water_level_m"] == 0.2  # the scenario's own, not in the file
    assert cfg["plan"]["safety_distance_m"] == 0.75  # half the configured width (D8)
    # Options on the command line win over the file.
    q = _run(
        *base, "--planner", "ta-bvns", "--rho-und-m", "7", "--vehicle-width-m", "1.8", cwd=tmp_path
    )
    assert q.returncode == 0, q.stderr
    cq = json.loads(q.stdout, parse_constant=_reject)["config"]
    assert (cq["plan"]["planner"], cq["cost"]["rho_und_m"], cq["vehicle"]["width_m"]) == (
        "ta-bvns",
        7.0,
        1.8,
    )
    assert cq["plan"]["smoother"] == "g2"
    # The effective configuration, written back as a file, reproduces the route.
    (tmp_path / "again.toml").write_text(to_toml(cfg), encoding="utf-8")
    r = _run("plan", "--scenario", "paper-50", "--config", "again.toml", "--json", cwd=tmp_path)
    again = json.loads(r.stdout, parse_constant=_reject)
    assert again["path"] == doc["path"] and again["config"] == cfg
    # And in the GeoJSON's route properties.
    s = _run(*base, "--out", "r.geojson", cwd=tmp_path)
    assert s.returncode == 0, s.stderr
    gj = json.loads((tmp_path / "r.geojson").read_text(), parse_constant=_reject)
    assert gj["features"][0]["properties"]["config"] == cfg


def test_cli_bad_config_is_one_line_exit_2(tmp_path: Path) -> None:
    (tmp_path / "v.toml").write_text("[vehicle]\nwheel_base = 3\n", encoding="utf-8")
    p = _run("plan", "--scenario", "paper-50", "--config", "v.toml", cwd=tmp_path)
    assert p.returncode == 2
    assert p.stderr.strip().splitlines() == [
        "error: v.toml: unknown key 'wheel_base' in [vehicle]; known: "
        + ", ".join(configfile.TABLES["vehicle"])
    ]


def test_the_readme_example_is_a_valid_file() -> None:
    readme = Path(__file__).resolve().parents[1] / "README.md"
    (block,) = readme.read_text(encoding="utf-8").split("```toml\n")[1:]
    cfg = parse(block.split("```", 1)[0], "README.md")
    assert cfg.cost_params().undulation_method == "roughness" and cfg.vehicle().width_m == 2.4
    assert cfg.plan == {"planner": "optimal"} and cfg.smoother == "g2" and cfg.seed == 1

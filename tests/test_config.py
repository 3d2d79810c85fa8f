"""The Python config dataclasses mirror the Rust structs field for field and default for
default: config is plain data, kept in step by this test."""

import dataclasses
import re

import offroad
import pytest
from offroad import _core
from offroad.config import PAPER_SURFACES, CostParams, SurfaceClass, Vehicle


def _rust_fields(struct: str) -> dict[str, str]:
    """Top-level `field: value` pairs of the Rust `Debug` text of a default struct."""
    text = dict(_core.core_defaults_debug())[struct]
    body = text[text.index("{") + 1 : text.rindex("}")]
    fields, depth, start = {}, 0, 0
    parts = []
    for i, ch in enumerate(body):
        if ch in "[{(":
            depth += 1
        elif ch in "]})":
            depth -= 1
        elif ch == "," and depth == 0:
            parts.append(body[start:i])
            start = i + 1
    parts.append(body[start:])
    for part in parts:
        if part.strip():
            name, _, value = part.partition(":")
            fields[name.strip()] = value.strip()
    return fields


CONFIGS = [
    (CostParams, "CostParams"),
    (Vehicle, "Vehicle"),
    (offroad.PlanOptions, "PlanOptions"),
    (offroad.FilterParams, "FilterParams"),
    (offroad.SmoothParams, "SmoothParams"),
]
#: Rust enum variants of the counts Python spells as numbers.
_COUNT_VARIANTS = {"optimal_neighbourhood": {8: "Eight", 24: "TwentyFour"}}


def _as_rust_debug(name: str, value: object) -> str:
    """A Python default written as the Rust `Debug` text of the same default."""
    if value is None:
        return "None"
    if isinstance(value, bool):
        return "true" if value else "false"
    if name in _COUNT_VARIANTS:
        return _COUNT_VARIANTS[name][value]  # type: ignore[index]
    if isinstance(value, str):  # a name parsed into a Rust enum: "ta-bvns" -> TaBvns
        return "".join(part.capitalize() for part in re.split(r"[-_]", value))
    return repr(value)


@pytest.mark.parametrize(("py_cls", "rust_name"), CONFIGS, ids=[c[1] for c in CONFIGS])
def test_field_names_match_rust(py_cls, rust_name):
    py_names = [f.name for f in dataclasses.fields(py_cls)]
    assert py_names == list(_rust_fields(rust_name))


@pytest.mark.parametrize(("py_cls", "rust_name"), CONFIGS, ids=[c[1] for c in CONFIGS])
def test_every_default_matches_rust(py_cls, rust_name):
    rust, py = _rust_fields(rust_name), py_cls()
    for f in dataclasses.fields(py_cls):
        if f.name == "surfaces":  # Table 1, compared row by row below
            continue
        value, text = getattr(py, f.name), rust[f.name]
        if isinstance(value, float) and not isinstance(value, bool):
            assert float(text) == value, f.name
        elif text.startswith("Some(") and text.endswith(")"):
            assert float(text[5:-1]) == value, f.name
        else:
            assert text == _as_rust_debug(f.name, value), f.name


def test_defaults_match_rust():
    rust = _rust_fields("CostParams")
    py = CostParams()
    for name in (
        "c",
        "k",
        "epsilon",
        "rho_obs_m",
        "rho_und_m",
        "undulation_threshold_m",
        "max_gradeability_percent",
    ):
        assert float(rust[name]) == getattr(py, name), name
    assert rust["water_level_m"] == "None" and py.water_level_m is None
    assert int(rust["default_surface"]) == py.default_surface
    assert rust["slope_method"].lower() == py.slope_method
    assert rust["undulation_method"].lower() == py.undulation_method
    # Table 1 as the Rust default holds it.
    rows = re.findall(
        r'SurfaceClass \{ name: "(\w+)", code: (\d+), fr_min: ([\d.e-]+), fr_max: ([\d.e-]+), k0: ([\d.]+) \}',
        rust["surfaces"],
    )
    assert [(n, int(c), float(a), float(b), float(k)) for n, c, a, b, k in rows] == [
        (s.name, s.code, s.fr_min, s.fr_max, s.k0) for s in PAPER_SURFACES
    ]
    rv, pv = _rust_fields("Vehicle"), Vehicle()
    for name in (
        "width_m",
        "wheelbase_m",
        "max_steering_deg",
        "max_curvature_per_m",
        "safety_distance_m",
        "roll_penalty",
    ):
        assert float(rv[name]) == getattr(pv, name), name
    # The heading limits are off by default on both sides (the paper's model).
    for name in ("max_pitch_up_percent", "max_pitch_down_percent", "max_roll_percent"):
        assert rv[name] == "None" and getattr(pv, name) is None, name


def test_paper_values():
    p = CostParams()
    assert (p.c, p.k, p.epsilon, p.rho_obs_m, p.rho_und_m, p.undulation_threshold_m) == (
        100,
        1,
        0.001,
        20,
        8,
        0.5,
    )
    assert p.max_gradeability_percent == 40
    assert [s.k0 for s in p.surfaces] == [5, 12, 23, 29, 40, 110]
    assert Vehicle().max_curvature_per_m == 0.15


@pytest.mark.parametrize(
    ("kwargs", "needle"),
    [
        ({"rho_obs_m": -1.0}, "rho_obs_m"),
        ({"rho_und_m": 0.0}, "rho_und_m"),
        ({"epsilon": float("nan")}, "epsilon"),
        ({"c": float("inf")}, "c must"),
        ({"max_gradeability_percent": 0.0}, "max_gradeability_percent"),
        ({"default_surface": 9}, "default_surface"),
        ({"surfaces": ()}, "at least one surface"),
        ({"surfaces": (SurfaceClass("x", 0, 0.5, 0.2, 1.0),)}, "fr_min <= fr_max"),
        ({"surfaces": (SurfaceClass("x", 6, 0.1, 0.2, 1.0),)}, "reserved"),
        ({"slope_method": "gdal"}, "slope_method"),
        ({"undulation_method": "tri"}, "undulation_method"),
        ({"water_level_m": float("nan")}, "water_level_m"),
    ],
)
def test_cost_params_rejects_bad_values(kwargs, needle):
    with pytest.raises(offroad.OffroadError, match=needle):
        CostParams(**kwargs)


@pytest.mark.parametrize(
    ("kwargs", "needle"),
    [
        ({"width_m": 0.0}, "width_m"),
        ({"width_m": -2.0}, "width_m"),
        ({"wheelbase_m": float("nan")}, "wheelbase_m"),
        ({"max_steering_deg": 95.0}, "max_steering_deg"),
        ({"max_curvature_per_m": 0.0}, "max_curvature_per_m"),
        ({"max_curvature_per_m": 1.0}, "exceeds what the steering allows"),
        ({"safety_distance_m": -0.5}, "safety_distance_m"),
        ({"safety_distance_m": float("inf")}, "safety_distance_m"),
        ({"max_pitch_up_percent": -1.0}, "max_pitch_up_percent"),
        ({"max_pitch_down_percent": float("nan")}, "max_pitch_down_percent"),
        ({"max_roll_percent": float("inf")}, "max_roll_percent"),
        ({"max_roll_percent": "steep"}, "max_roll_percent"),
        ({"roll_penalty": -0.1}, "roll_penalty"),
        ({"roll_penalty": None}, "roll_penalty"),
    ],
)
def test_vehicle_rejects_bad_values(kwargs, needle):
    with pytest.raises(offroad.InvalidParameterError, match=needle):
        Vehicle(**kwargs)


def test_configs_are_frozen():
    with pytest.raises(dataclasses.FrozenInstanceError):
        CostParams().c = 1.0  # type: ignore[misc]
    with pytest.raises(dataclasses.FrozenInstanceError):
        Vehicle().width_m = 1.0  # type: ignore[misc]


@pytest.mark.parametrize(
    ("make", "needle"),
    [
        (lambda: offroad.PlanOptions(alpha=-1.0), "alpha"),
        (lambda: offroad.PlanOptions(max_time_ms=0.0), "max_time_ms"),
        (lambda: offroad.PlanOptions(max_expansions=0), "max_expansions"),
        (lambda: offroad.PlanOptions(optimal_neighbourhood=12), "optimal_neighbourhood"),
        (lambda: offroad.FilterParams(cost_ratio_max=0.5), "cost_ratio_max"),
        (lambda: offroad.FilterParams(max_turn_deg=200.0), "max_turn_deg"),
        (lambda: offroad.SmoothParams(sample_spacing_m=0.0), "sample_spacing_m"),
        (lambda: offroad.SmoothParams(alpha_min=float("nan")), "alpha_min"),
    ],
)
def test_plan_filter_and_smooth_params_validate_at_construction(make, needle):
    # The core's own rules, before any planning or smoothing runs.
    with pytest.raises(offroad.InvalidParameterError, match=needle):
        make()

"""Issue #13 item 3, "Sample spacing": the automatic `SmoothParams.sample_spacing_m` (a
quarter of the smaller cell side), the checks holding between samples (the exact curvature
maximum of each piece), the reported cost against independent recomputations, the option in
`offroad.plan` / `plan_route` / `offroad plan --sample-spacing-m`, and outputs that grow
with the cells a route crosses, not with its length in metres."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import offroad
import pytest
from offroad import Dem, SmoothParams, Terrain, Vehicle
from offroad.errors import InvalidParameterError
from offroad.smoothing import MAX_TURN_PER_SAMPLE_DEG, auto_sample_spacing_m

from tests import reference_costs as ref


def run(*args: object, cwd: object = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "offroad", *map(str, args)],
        capture_output=True,
        text=True,
        cwd=cwd,
        timeout=600,
    )


def _reject(constant: str) -> None:
    raise ValueError(f"non-strict JSON constant {constant}")


def loads(text: str):
    return json.loads(text, parse_constant=_reject)


def steps(sp: offroad.SmoothedPath) -> np.ndarray:
    return np.hypot(*np.diff(sp.xy, axis=0).T)


def line_cells(a: tuple[int, int], b: tuple[int, int]) -> list[tuple[int, int]]:
    """Unit grid moves from a to b along a row, a column or a diagonal."""
    n = max(abs(b[0] - a[0]), abs(b[1] - a[1]))
    dr, dc = np.sign(b[0] - a[0]), np.sign(b[1] - a[1])
    return [(int(a[0] + k * dr), int(a[1] + k * dc)) for k in range(n + 1)]


# --- the rule -------------------------------------------------------------------------------


def test_the_automatic_spacing_is_a_quarter_of_the_smaller_cell_side() -> None:
    assert auto_sample_spacing_m((1.0, 1.0)) == 0.25
    assert auto_sample_spacing_m((30.0, 30.0)) == 7.5
    assert auto_sample_spacing_m((30.0, 20.0)) == 5.0
    assert auto_sample_spacing_m((0.5, 2.0)) == 0.125
    # 30 arc-seconds at 45° N: about 655 m east-west by 926 m north-south.
    assert auto_sample_spacing_m((655.0, 926.0)) == 163.75
    p = SmoothParams()
    assert p.sample_spacing_m is None
    assert p.spacing_for((10.0, 4.0)) == 1.0
    assert SmoothParams(sample_spacing_m=0.3).spacing_for((10.0, 4.0)) == 0.3
    assert MAX_TURN_PER_SAMPLE_DEG == 2.0
    for bad in (0.0, -1.0, math.nan, math.inf):
        with pytest.raises(InvalidParameterError, match="sample_spacing_m"):
            SmoothParams(sample_spacing_m=bad)


@pytest.mark.parametrize(("dx", "dy"), [(1.0, 1.0), (2.0, 2.0), (3.0, 1.5), (0.5, 0.8)])
def test_the_core_samples_at_the_same_rule(dx: float, dy: float) -> None:
    t = Terrain(Dem(np.zeros((30, 30)), cell_size_m=(dx, dy)))
    cells = line_cells((2, 2), (25, 25)) + line_cells((25, 25), (25, 28))[1:]
    v = Vehicle(width_m=0.2 * min(dx, dy))
    for smoother in ("bezier", "g2"):
        sp = offroad.smooth(t, cells, vehicle=v, smoother=smoother)
        assert sp.sample_spacing_m == min(dx, dy) / 4
        assert steps(sp).max() <= sp.sample_spacing_m * (1 + 1e-12)
        fixed = offroad.smooth(
            t,
            cells,
            vehicle=v,
            smoother=smoother,
            smooth_params=SmoothParams(sample_spacing_m=0.37),
        )
        assert fixed.sample_spacing_m == 0.37
        assert steps(fixed).max() <= 0.37 * (1 + 1e-12)


def test_a_straight_route_has_its_spacing_and_a_curve_its_two_degrees() -> None:
    t = Terrain(Dem(np.zeros((80, 80)), cell_size_m=2.0))
    # Straight: 60 cells of 2 m at 0.5 m, 240 steps (the G2 smoother's line has uniform speed).
    sp = offroad.smooth(t, line_cells((40, 5), (40, 65)), smoother="g2")
    assert sp.sample_spacing_m == 0.5
    assert len(sp.s) - 1 in (240, 241)
    assert np.all(np.abs(sp.curvature) == 0.0)
    # A turn: between samples the heading turns by at most 2 degrees.
    cells = line_cells((70, 5), (70, 45)) + line_cells((70, 45), (30, 45))[1:]
    for smoother in ("bezier", "g2"):
        sp = offroad.smooth(t, cells, smoother=smoother)
        turn = np.abs(np.angle(np.exp(1j * np.diff(sp.heading))))
        assert turn.max() <= math.radians(MAX_TURN_PER_SAMPLE_DEG) * (1 + 1e-9), smoother
        assert np.degrees(np.abs(np.angle(np.exp(1j * (sp.heading[-1] - sp.heading[0]))))) > 80


def test_plan_and_plan_route_take_the_spacing() -> None:
    sc = offroad.scenarios.paper(50)
    t = sc.terrain
    r = offroad.plan(t, sc.start, sc.goal, "optimal", smooth=True)
    assert r.smoothed is not None and r.smoothed.sample_spacing_m == 0.25
    r = offroad.plan(t, sc.start, sc.goal, "optimal", smooth=True, sample_spacing_m=0.5)
    assert r.smoothed is not None and r.smoothed.sample_spacing_m == 0.5
    assert steps(r.smoothed).max() <= 0.5 * (1 + 1e-12)
    route = offroad.plan_route(
        t, [sc.start, (25, 25), sc.goal], "optimal", smooth=True, sample_spacing_m=0.5
    )
    assert route.smoothed is not None and route.smoothed.sample_spacing_m == 0.5
    assert all(
        leg.smoothed is not None and leg.smoothed.sample_spacing_m == 0.5 for leg in route.legs
    )
    assert steps(route.smoothed).max() <= 0.5 * (1 + 1e-12)
    for bad in (0.0, -2.0, math.nan, "1", True):
        with pytest.raises(InvalidParameterError, match="sample_spacing_m"):
            offroad.plan(t, sc.start, sc.goal, smooth=True, sample_spacing_m=bad)  # type: ignore[arg-type]
        with pytest.raises(InvalidParameterError, match="sample_spacing_m"):
            offroad.plan_route(t, [sc.start, sc.goal], smooth=True, sample_spacing_m=bad)  # type: ignore[arg-type]


def test_a_route_through_a_router_keeps_the_spacing() -> None:
    sc = offroad.scenarios.paper(50)
    router = offroad.Router(sc.terrain, landmarks=2, threads=1)
    route = offroad.plan_route(
        sc.terrain,
        [sc.start, sc.goal],
        "optimal",
        router=router,
        smooth=True,
        sample_spacing_m=0.75,
    )
    assert route.smoothed is not None and route.smoothed.sample_spacing_m == 0.75
    plain = offroad.plan(
        sc.terrain, sc.start, sc.goal, "optimal", smooth=True, sample_spacing_m=0.75
    )
    assert plain.smoothed is not None
    np.testing.assert_array_equal(route.smoothed.xy, plain.smoothed.xy)


# --- the curvature check holds between samples ------------------------------------------------


def _paper_cubic(p0, p3, t0, t3, alpha):
    p0, p3, t0, t3 = (np.asarray(v, dtype=np.float64) for v in (p0, p3, t0, t3))
    chord = float(np.hypot(*(p3 - p0)))
    return np.array([p0, p0 + alpha * chord * t0, p3 - alpha * chord * t3, p3])


def _bezier_kappa(p: np.ndarray, t: np.ndarray) -> np.ndarray:
    s = 1.0 - t
    d1 = (
        3 * (s * s)[:, None] * (p[1] - p[0])
        + 6 * (s * t)[:, None] * (p[2] - p[1])
        + 3 * (t * t)[:, None] * (p[3] - p[2])
    )
    d2 = 6 * s[:, None] * (p[2] - 2 * p[1] + p[0]) + 6 * t[:, None] * (p[3] - 2 * p[2] + p[1])
    return (d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]) / np.hypot(d1[:, 0], d1[:, 1]) ** 3


def _bezier_point(p: np.ndarray, t: np.ndarray) -> np.ndarray:
    s = (1.0 - t)[:, None]
    t = t[:, None]
    return s**3 * p[0] + 3 * s * s * t * p[1] + 3 * s * t * t * p[2] + t**3 * p[3]


def _l_corridor() -> tuple[Terrain, list[tuple[int, int]]]:
    """Flat 1 m cells; the grid path runs 40 m east along row 45, then 40 m north along
    column 42; the inside of the corner is blocked, so the key polyline is forced
    (start, corner, end) and the Bézier piece after the corner turns 90° in 40 m."""
    rows, cols = 50, 70
    obstacles = np.zeros((rows, cols), dtype=bool)
    obstacles[0:45, 0:42] = True
    t = Terrain(Dem(np.zeros((rows, cols))), obstacles=obstacles)
    cells = line_cells((45, 2), (45, 42)) + line_cells((45, 42), (5, 42))[1:]
    return t, cells


def test_a_curvature_peak_between_the_old_samples_is_caught() -> None:
    t, cells = _l_corridor()
    # Only the paper's first factor, no repair: the piece is the alpha = 0.4 cubic, or the
    # segment stays straight and leaves a sharp corner.
    params = SmoothParams(
        sample_spacing_m=10.0, alpha_start=0.4, alpha_min=0.4, repair_corners=False
    )
    p = _paper_cubic((42.5, -45.5), (42.5, -5.5), (1.0, 0.0), (0.0, 1.0), 0.4)
    dense = float(np.abs(_bezier_kappa(p, np.linspace(0, 1, 200_001))).max())
    # Before 0.2.0 the piece was checked at its samples only: t = j/n with n from the
    # speed bound 3 max|P_i+1 - P_i| / spacing, 9 points at 10 m; they miss the peak.
    legs = np.hypot(*np.diff(p, axis=0).T)
    n_old = math.ceil(3 * legs.max() / 10.0)
    at_points = float(np.abs(_bezier_kappa(p, np.arange(n_old + 1) / n_old)).max())
    assert n_old == 9 and at_points < 0.18 < 0.2 < dense < 0.213
    narrow = Vehicle(width_m=0.5, max_curvature_per_m=0.2)
    sp = offroad.smooth(t, cells, vehicle=narrow, smooth_params=params, smoother="bezier")
    assert [tuple(c) for c in sp.key_cells] == [(45, 2), (45, 42), (5, 42)]
    # The old check would have passed this curve (every sample within 0.2); the exact one
    # refuses it, so the corner stays sharp and the path is reported infeasible.
    assert not sp.feasible
    assert {v.kind for v in sp.violations} == {"curvature"}
    assert all(v.value == math.inf for v in sp.violations)
    # The same verdict at the automatic spacing: it does not depend on the samples.
    auto = offroad.smooth(
        t,
        cells,
        vehicle=narrow,
        smooth_params=SmoothParams(alpha_start=0.4, alpha_min=0.4, repair_corners=False),
        smoother="bezier",
    )
    assert not auto.feasible and {v.kind for v in auto.violations} == {"curvature"}
    # With kappa_max above the true peak the cubic is kept and its samples lie on it.
    wide_turn = Vehicle(width_m=0.5, max_curvature_per_m=0.22)
    sp = offroad.smooth(t, cells, vehicle=wide_turn, smooth_params=params, smoother="bezier")
    assert sp.feasible, sp.violations[:3]
    corner = int(np.argmin(np.hypot(*(sp.xy - t.dem.local_to_xy([[42.5, -45.5]])[0]).T)))
    piece = t.dem.xy_to_local(sp.xy[corner:])
    on_curve = _bezier_point(p, np.linspace(0, 1, 400_001))
    gap = [float(np.min(np.hypot(*(on_curve - q).T))) for q in piece]
    assert max(gap) < 1e-3, max(gap)
    assert dense <= wide_turn.max_curvature_per_m


# --- the cost ----------------------------------------------------------------------------------


def _ref_local(t: Terrain, xy: np.ndarray) -> np.ndarray:
    local = t.dem.xy_to_local(np.asarray(xy, dtype=np.float64))
    return np.column_stack([local[:, 0], -local[:, 1]])


@pytest.mark.parametrize("smoother", ["bezier", "g2"])
@pytest.mark.parametrize(("size", "seed"), [(50, 0), (50, 3), (100, 1)])
def test_the_reported_cost_is_the_integral_along_the_written_samples(
    size: int, seed: int, smoother: str
) -> None:
    sc = offroad.scenarios.paper(size, seed=seed)
    t = sc.terrain
    r = offroad.plan(t, sc.start, sc.goal, "optimal", inflate_by_vehicle=True)
    sp = offroad.smooth(t, r, smoother=smoother)  # type: ignore[arg-type]
    assert sp.sample_spacing_m == 0.25
    m = offroad.evaluate(t, sp)
    terrain, _, _ = ref.curve_cost(ref.as_layers(t), _ref_local(t, sp.xy), t.cell_size_m)
    assert m.terrain_cost == pytest.approx(terrain, rel=1e-9)
    assert m.length_2d_m == pytest.approx(float(sp.s[-1]), rel=1e-12)


def _max_gap(a: np.ndarray, b: np.ndarray) -> float:
    """The largest distance from a point of `a` to the nearest point of `b`."""
    out = 0.0
    for i in range(0, len(a), 64):
        d = a[i : i + 64, None, :] - b[None, :, :]
        out = max(out, float(np.hypot(d[..., 0], d[..., 1]).min(axis=1).max()))
    return out


def test_the_rate_integral_does_not_depend_on_the_spacing() -> None:
    """The same curve sampled at the automatic spacing and 25 times finer crosses the
    same cells for the same lengths: the per-metre part of the integral agrees to 1e-3
    (measured: within 6e-4 on these maps).
    (The climb term, k0 per entered cell, is left out: it counts every cell a polyline
    enters, however briefly, so it changes with any resampling; docs/smoothing.md.)"""
    compared = 0
    for size, seed in [(50, 0), (50, 1), (50, 2), (50, 3), (50, 4), (100, 0), (100, 1)]:
        sc = offroad.scenarios.paper(size, seed=seed)
        t = sc.terrain
        layers = {name: np.asarray(getattr(t, name)) for name in ref.LAYER_FIELDS}
        layers["slope_penalty"] = np.zeros_like(layers["slope_penalty"])
        rates = ref.Layers(**layers, cell_size_m=t.cell_size_m)
        r = offroad.plan(t, sc.start, sc.goal, "optimal", inflate_by_vehicle=True)
        for smoother in ("bezier", "g2"):
            auto = offroad.smooth(t, r, smoother=smoother)  # type: ignore[arg-type]
            fine = offroad.smooth(
                t,
                r,
                smoother=smoother,  # type: ignore[arg-type]
                smooth_params=SmoothParams(sample_spacing_m=0.01),
            )
            if not np.array_equal(auto.key_cells, fine.key_cells):
                continue
            # The same curve (the choice of factor or blend size compares costs, so it
            # may differ, by a cell's width or by a centimetre): every automatic sample
            # within 2.5 cm of a fine one.
            if _max_gap(auto.xy, fine.xy) > 0.025:
                continue
            a = ref.curve_cost(rates, _ref_local(t, auto.xy), t.cell_size_m)[0]
            b = ref.curve_cost(rates, _ref_local(t, fine.xy), t.cell_size_m)[0]
            assert a == pytest.approx(b, rel=1e-3), (size, seed, smoother)
            assert len(fine.s) > 15 * len(auto.s)
            compared += 1
    assert compared >= 5


# --- outputs in proportion ---------------------------------------------------------------------


def test_the_samples_grow_with_the_cells_crossed_not_the_metres() -> None:
    """The same map and grid path on 1 m and on 30 m cells, the vehicle scaled alike:
    the same key cells and the same number of samples, 30 times as far apart."""
    rows, cols = 60, 60
    obstacles = np.zeros((rows, cols), dtype=bool)
    obstacles[10:40, 20:24] = True
    obstacles[30:50, 36:40] = True
    base = Terrain(Dem(np.zeros((rows, cols))), obstacles=obstacles, seed=3)
    cells = offroad.plan(base, (50, 5), (5, 55), "optimal", inflate_by_vehicle=True).cells
    out = {}
    for scale in (1.0, 30.0):
        t = Terrain(
            Dem(np.zeros((rows, cols)), cell_size_m=scale),
            obstacles=obstacles,
            seed=3,
            params=offroad.CostParams(rho_obs_m=20.0 * scale, rho_und_m=8.0 * scale),
        )
        v = Vehicle(width_m=1.0 * scale, max_curvature_per_m=0.15 / scale)
        out[scale] = [offroad.smooth(t, cells, vehicle=v, smoother=s) for s in ("bezier", "g2")]
    for a, b in zip(out[1.0], out[30.0], strict=True):
        np.testing.assert_array_equal(a.key_cells, b.key_cells)
        assert b.sample_spacing_m == 30 * a.sample_spacing_m == 7.5
        assert abs(len(a.s) - len(b.s)) <= 2, (len(a.s), len(b.s))
        assert a.feasible == b.feasible
        # About four samples per cell of route, plus the curves' own.
        assert len(b.s) <= 4.5 * b.length_m / 30.0 + 100


def test_cli_round_trip_and_output_sizes(tmp_path) -> None:
    rng = np.random.default_rng(4)
    yy, xx = np.mgrid[0:60, 0:60].astype(float)
    z = 3.0 * np.sin(xx / 9.0) + 2.0 * np.cos(yy / 11.0) + 0.05 * rng.standard_normal((60, 60))
    np.save(tmp_path / "dem.npy", z)
    common = ("plan", tmp_path / "dem.npy", "--cell-size-m", 2, "--start", "3,3", "--goal", "55,50")
    sizes = {}
    for flag, want in (
        ((), 0.5),
        (("--sample-spacing-m", 1.25), 1.25),
        (("--sample-spacing-m", 0.1), 0.1),
    ):
        tag = str(want)
        out, csv = tmp_path / f"r{tag}.geojson", tmp_path / f"r{tag}.csv"
        p = run(*common, *flag, "--out", out, "--csv", csv, "--json")
        assert p.returncode in (0, 3), p.stderr
        doc = loads(p.stdout)
        sm = doc["path"]["smoothed"]
        assert sm["sample_spacing_m"] == want
        s = np.asarray(sm["s"])
        xy = np.column_stack([sm["x"], sm["y"]])
        assert np.hypot(*np.diff(xy, axis=0).T).max() <= want * (1 + 1e-9)
        route = loads(out.read_text(encoding="utf-8"))["features"][0]
        assert route["properties"]["sample_spacing_m"] == want
        assert len(route["geometry"]["coordinates"]) == len(s)
        assert len(csv.read_text(encoding="utf-8").splitlines()) == len(s) + 1
        sizes[want] = (len(s), out.stat().st_size + csv.stat().st_size + len(p.stdout))
    # The written route grows with its samples: 5 times closer, about 5 times the bytes.
    n_auto, bytes_auto = sizes[0.5]
    n_fine, bytes_fine = sizes[0.1]
    assert 4.0 < n_fine / n_auto < 5.5 and 3.0 < bytes_fine / bytes_auto < 5.5
    for bad in ("0", "-1", "nan", "inf"):
        p = run(*common, "--sample-spacing-m", bad)
        assert p.returncode == 2, (bad, p.stderr)
        assert p.stdout == "" and len(p.stderr.strip().splitlines()) == 1
        assert "--sample-spacing-m must be a number of metres > 0" in p.stderr


def test_the_option_is_documented_in_the_planner_group() -> None:
    p = run("plan", "--help")
    assert p.returncode == 0
    text = p.stdout
    group = text[text.index("\nplanner:") : text.index("\nvehicle:")]
    assert "--sample-spacing-m METRES" in group
    assert "a quarter of the smaller cell side" in " ".join(group.split())

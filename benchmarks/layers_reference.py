"""Synthetic DEMs and a numpy/scipy reference of every terrain layer (bench_layers.py).

`make_dem` draws a realistic, seeded 1 m DEM: smooth relief, a few steep cones
(flanks above the 40 % limit), rough patches (3×3 σ above 0.5 m), rectangular
obstacles and the six surface classes of Table 1 with `f_r` sampled per cell.

`reference_layers` recomputes the layers independently of the Rust core, the
straightforward way: the paper's slope window (D2) with `np.pad(mode="edge")`,
σ and the plane-fit roughness (D5) over the in-map cells of each 3×3 window,
and the potential field (D6, Eq. 8) as `scipy.signal.fftconvolve` of each hazard
mask with the Eq. 8 kernel (centre term included).
"""

from __future__ import annotations

import math
import time

import numpy as np
from offroad.config import PAPER_SURFACES, CostParams
from scipy import ndimage, signal


def make_dem(n: int, seed: int) -> dict[str, np.ndarray]:
    """A seeded n×n DEM at 1 m with surface codes, `f_r` and an obstacle mask."""
    rng = np.random.default_rng(seed)
    # Smooth relief: a coarse random grid (one node per 128 m), cubic upsampling.
    step = 128
    m = n // step + 2
    coarse = rng.normal(0.0, 6.0, (m, m))
    z = ndimage.zoom(coarse, step, order=3)[:n, :n].astype(np.float64)
    z += 20.0
    # Steep cones: slope 0.6 (60 % > 40 %), radius 15-40 m.
    for _ in range(max(2, n * n // 100_000)):
        r0, c0 = rng.integers(0, n, 2)
        radius = rng.uniform(15.0, 40.0)
        height = 0.6 * radius
        h = int(radius) + 1
        rs, re = max(0, r0 - h), min(n, r0 + h + 1)
        cs, ce = max(0, c0 - h), min(n, c0 + h + 1)
        rr, cc = np.ogrid[rs:re, cs:ce]
        d = np.hypot(rr - r0, cc - c0)
        z[rs:re, cs:ce] += height * np.clip(1.0 - d / radius, 0.0, None)
    # Rough patches: ground noise of 0.8 m inside disks of 8-25 m.
    for _ in range(max(2, n * n // 50_000)):
        r0, c0 = rng.integers(0, n, 2)
        radius = rng.uniform(8.0, 25.0)
        h = int(radius) + 1
        rs, re = max(0, r0 - h), min(n, r0 + h + 1)
        cs, ce = max(0, c0 - h), min(n, c0 + h + 1)
        rr, cc = np.ogrid[rs:re, cs:ce]
        inside = np.hypot(rr - r0, cc - c0) <= radius
        z[rs:re, cs:ce] += np.where(inside, rng.normal(0.0, 0.8, inside.shape), 0.0)
    # Rectangular obstacles (tree blocks), 2-12 m a side.
    obstacles = np.zeros((n, n), dtype=bool)
    for _ in range(max(4, n * n // 5_000)):
        r0, c0 = rng.integers(0, n, 2)
        hgt, wid = rng.integers(2, 13, 2)
        obstacles[r0 : r0 + hgt, c0 : c0 + wid] = True
    # Surface zones (64 m blocks) of the six classes, f_r uniform inside each range.
    zone = 64
    k = n // zone + 1
    codes = rng.choice(6, size=(k, k), p=[0.08, 0.1, 0.07, 0.25, 0.4, 0.1]).astype(np.uint8)
    surface = np.repeat(np.repeat(codes, zone, axis=0), zone, axis=1)[:n, :n].copy()
    lo = np.array([s.fr_min for s in PAPER_SURFACES])
    hi = np.array([s.fr_max for s in PAPER_SURFACES])
    fr = lo[surface] + (hi - lo)[surface] * rng.random((n, n))
    return {
        "elevation": np.ascontiguousarray(z),
        "surface": surface,
        "rolling_resistance": fr,
        "obstacles": obstacles,
    }


def _shifted(padded: np.ndarray, dr: int, dc: int, rows: int, cols: int) -> np.ndarray:
    """The view of a 1-padded array shifted by (dr, dc)."""
    return padded[1 + dr : 1 + dr + rows, 1 + dc : 1 + dc + cols]


def slope_paper(z: np.ndarray, dx: float, dy: float) -> tuple[np.ndarray, np.ndarray]:
    """Slope percent and θ by the paper's 3×3 window (Eq. 2-5), edges replicated."""
    rows, cols = z.shape
    p = np.pad(z, 1, mode="edge")
    z1, z2, z3 = (_shifted(p, -1, dc, rows, cols) for dc in (-1, 0, 1))
    z4, z6 = _shifted(p, 0, -1, rows, cols), _shifted(p, 0, 1, rows, cols)
    z7, z8, z9 = (_shifted(p, 1, dc, rows, cols) for dc in (-1, 0, 1))
    fx = ((z1 + z2 + z3) - (z7 + z8 + z9)) / (6.0 * dy)
    fy = ((z3 + z6 + z9) - (z1 + z4 + z7)) / (6.0 * dx)
    g = np.sqrt(fx * fx + fy * fy)
    return 100.0 * g, np.arctan(g)


def _sigma_roughness_general(z: np.ndarray, dx: float, dy: float) -> tuple[np.ndarray, np.ndarray]:
    """σ and roughness for any window (NaN-padded, in-map cells only): used on the border."""
    rows, cols = z.shape
    p = np.pad(z, 1, mode="constant", constant_values=np.nan)
    offsets = [(dr, dc) for dr in (-1, 0, 1) for dc in (-1, 0, 1)]
    n = np.zeros_like(z)
    su, sv, sw = np.zeros_like(z), np.zeros_like(z), np.zeros_like(z)
    for dr, dc in offsets:
        s = _shifted(p, dr, dc, rows, cols)
        ok = ~np.isnan(s)
        n += ok
        su += ok * (dc * dx)
        sv += ok * (dr * dy)
        sw += np.where(ok, s - z, 0.0)
    mu, mv, mw = su / n, sv / n, sw / n
    suu, svv, suv, suw, svw, sww = (np.zeros_like(z) for _ in range(6))
    for dr, dc in offsets:
        s = _shifted(p, dr, dc, rows, cols)
        ok = ~np.isnan(s)
        u = np.where(ok, dc * dx - mu, 0.0)
        v = np.where(ok, dr * dy - mv, 0.0)
        w = np.where(ok, s - z - mw, 0.0)
        suu += u * u
        svv += v * v
        suv += u * v
        suw += u * w
        svw += v * w
        sww += w * w
    sigma = np.sqrt(sww / n)
    det = suu * svv - suv * suv
    b = (svv * suw - suv * svw) / det
    c = (suu * svw - suv * suw) / det
    ss = np.zeros_like(z)
    for dr, dc in offsets:
        s = _shifted(p, dr, dc, rows, cols)
        ok = ~np.isnan(s)
        res = np.where(ok, (s - z - mw) - b * (dc * dx - mu) - c * (dr * dy - mv), 0.0)
        ss += res * res
    return sigma, np.sqrt(ss / n)


def sigma_roughness(z: np.ndarray, dx: float, dy: float) -> tuple[np.ndarray, np.ndarray]:
    """σ (population std) and plane-fit residual std over the in-map 3×3 cells (D5).

    Interior cells have the full, symmetric window: the plane's slopes are
    `Σu·w / 6dx²` and `Σv·w / 6dy²`, and the residuals are formed explicitly.
    Border cells (fewer window cells) use the general least-squares fit.
    Assumes a DEM without NaN (as `make_dem` draws).
    """
    rows, cols = z.shape
    sigma, rough = np.empty_like(z), np.empty_like(z)
    zc = z[1:-1, 1:-1]
    w = {
        (dr, dc): z[1 + dr : rows - 1 + dr, 1 + dc : cols - 1 + dc] - zc
        for dr in (-1, 0, 1)
        for dc in (-1, 0, 1)
    }
    mw = sum(w.values()) / 9.0
    sww = sum((wi - mw) ** 2 for wi in w.values())
    b = (
        (sum(w[(dr, 1)] for dr in (-1, 0, 1)) - sum(w[(dr, -1)] for dr in (-1, 0, 1)))
        * dx
        / (6.0 * dx * dx)
    )
    c = (
        (sum(w[(1, dc)] for dc in (-1, 0, 1)) - sum(w[(-1, dc)] for dc in (-1, 0, 1)))
        * dy
        / (6.0 * dy * dy)
    )
    ss = sum(((wi - mw) - b * (dc * dx) - c * (dr * dy)) ** 2 for (dr, dc), wi in w.items())
    sigma[1:-1, 1:-1] = np.sqrt(sww / 9.0)
    rough[1:-1, 1:-1] = np.sqrt(ss / 9.0)
    top, bottom = _sigma_roughness_general(z[:2], dx, dy), _sigma_roughness_general(z[-2:], dx, dy)
    left, right = (
        _sigma_roughness_general(z[:, :2], dx, dy),
        _sigma_roughness_general(z[:, -2:], dx, dy),
    )
    for out, k in ((sigma, 0), (rough, 1)):
        out[0, :], out[-1, :] = top[k][0], bottom[k][-1]
        out[:, 0], out[:, -1] = left[k][:, 0], right[k][:, -1]
    return sigma, rough


def eq8_kernel(dx: float, dy: float, k: float, eps: float, rho: float) -> np.ndarray:
    """The Eq. 8 kernel `½k(1/(d+ε) − 1/ρ)²` for d ≤ ρ on the cell offsets, centre included."""
    hr, hc = math.floor(rho / dy), math.floor(rho / dx)
    dr, dc = np.mgrid[-hr : hr + 1, -hc : hc + 1]
    d = np.hypot(dr * dy, dc * dx)
    t = 1.0 / (d + eps) - 1.0 / rho
    return np.where(d <= rho, 0.5 * k * t * t, 0.0)


def reference_layers(
    dem: dict[str, np.ndarray], dx: float = 1.0, dy: float = 1.0, params: CostParams | None = None
) -> tuple[dict[str, np.ndarray], dict[str, float]]:
    """Every layer by numpy/scipy, and the wall time of each step (ms)."""
    params = CostParams() if params is None else params
    times: dict[str, float] = {}
    z = dem["elevation"]
    t0 = time.perf_counter()
    slope, theta = slope_paper(z, dx, dy)
    times["slope"] = (time.perf_counter() - t0) * 1e3
    t0 = time.perf_counter()
    sigma, roughness = sigma_roughness(z, dx, dy)
    times["sigma_roughness"] = (time.perf_counter() - t0) * 1e3
    t0 = time.perf_counter()
    k0 = np.array([s.k0 for s in params.surfaces])
    surface_cost = params.c * dem["rolling_resistance"]
    slope_penalty = k0[dem["surface"]]
    impassable = dem["obstacles"] | (slope > params.max_gradeability_percent)
    undulating = ~impassable & (sigma > params.undulation_threshold_m)
    times["surface_masks"] = (time.perf_counter() - t0) * 1e3
    t0 = time.perf_counter()
    k_obs = eq8_kernel(dx, dy, params.k, params.epsilon, params.rho_obs_m)
    k_und = eq8_kernel(dx, dy, params.k, params.epsilon, params.rho_und_m)
    potential = signal.fftconvolve(impassable.astype(np.float64), k_obs, mode="same")
    potential += signal.fftconvolve(undulating.astype(np.float64), k_und, mode="same")
    times["potential_fft"] = (time.perf_counter() - t0) * 1e3
    times["total"] = sum(times.values())
    layers = {
        "slope_percent": slope,
        "theta": theta,
        "sigma": sigma,
        "roughness": roughness,
        "surface_cost": surface_cost,
        "slope_penalty": slope_penalty,
        "impassable": impassable,
        "undulating": undulating,
        "potential": potential,
    }
    return layers, times

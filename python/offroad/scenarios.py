"""The paper's test maps (Sec. 7.1, D14): seeded, deterministic, every layer exercised.

A square map of ``size_m`` × ``size_m`` one-metre cells, start ``(5, 5)`` and goal
``(N−5, N−5)`` (row, col) — ``[5, 5]`` and ``[45, 45]`` on the 50 m map, as in the
paper. All randomness comes from ``numpy.random.default_rng(seed)``, so a seed
fixes the map, its surfaces and every sampled ``f_r``. The map holds:

- smooth hills everywhere, plus a few steep mountains (flanks above 40 %: too steep);
- a lake: a bowl whose floor lies below ``water_level_m = 0.2`` m (the paper's
  ``Z < 0.2 m`` rule, set in the scenario's ``CostParams``);
- rectangular tree blocks (the obstacle mask), half of them near the diagonal so
  that they force detours;
- rough patches (noisy ground: 3×3 σ above the 0.5 m threshold, D5);
- dirt, gravel and sand zones (all six classes of Table 1) and a gravel track;
- a reserved corridor (the track, bending away from the diagonal) that no lake,
  tree, rough patch or mountain touches, and a check that the goal is reachable.

Feature sizes grow with the map (``√(N/50)``) and their number with ``N/50``, so
the three paper maps look alike. ``docs/scenarios.md`` lists their layer fractions
(:func:`scenarios_markdown`).
"""

from __future__ import annotations

import itertools
import math
from collections import deque
from dataclasses import dataclass

import numpy as np

from offroad.config import OBSTACLE_CODE, WATER_CODE, CostParams
from offroad.errors import InternalError, InvalidParameterError
from offroad.terrain import Terrain

__all__ = ["Scenario", "layer_fractions", "paper", "paper_inputs", "scenarios_markdown"]

#: The paper's water rule: cells below 0.2 m are a lake (Sec. 2.1).
PAPER_WATER_LEVEL_M = 0.2
_TRACK_CODE = 1  # compacted_gravel
_ZONE_CODES = (4, 3, 1, 0, 2, 5)  # dirt, firm_dirt, compacted, smooth, washboard, sand
_ZONE_WEIGHTS = (0.4, 0.25, 0.1, 0.08, 0.07, 0.1)
_MAX_ATTEMPTS = 20


@dataclass(frozen=True)
class Scenario:
    """A planning problem: the terrain and the start and goal cells ``(row, col)``."""

    name: str
    terrain: Terrain
    start: tuple[int, int]
    goal: tuple[int, int]
    size_m: int
    seed: int


def paper(size_m: int = 200, seed: int = 0) -> Scenario:
    """The paper-style map of ``size_m`` × ``size_m`` metres at 1 m cells (D14).

    Args:
        size_m: side of the square map in metres (= cells), at least 20; the
            paper uses 50, 100 and 200.
        seed: seed of every random choice (layout, surfaces, ``f_r``).

    Raises:
        InvalidParameterError: ``size_m`` is not an integer ≥ 20 or ``seed`` is
            negative.

    >>> sc = paper(50, seed=1)
    >>> sc.start, sc.goal, sc.terrain.shape
    ((5, 5), (45, 45), (50, 50))
    """
    inputs, start, goal = _inputs(size_m, seed)
    params = CostParams(water_level_m=PAPER_WATER_LEVEL_M)
    terrain = Terrain(
        inputs["elevation"],
        surface=inputs["surface"],
        rolling_resistance=inputs["rolling_resistance"],
        obstacles=inputs["obstacles"],
        params=params,
        seed=seed,
    )
    if not _reachable(terrain.impassable, start, goal):
        raise InternalError(f"paper({size_m}, seed={seed}): the goal is not reachable")
    return Scenario(f"paper-{size_m}m-seed{seed}", terrain, start, goal, size_m, seed)


def paper_inputs(size_m: int = 200, seed: int = 0) -> dict[str, np.ndarray]:
    """The raw inputs of :func:`paper`: ``elevation`` (m), ``surface`` (codes),
    ``rolling_resistance`` (``f_r``, NaN on water and trees) and ``obstacles`` (bool).
    """
    return _inputs(size_m, seed)[0]


def _inputs(
    size_m: int, seed: int
) -> tuple[dict[str, np.ndarray], tuple[int, int], tuple[int, int]]:
    if isinstance(size_m, bool) or not isinstance(size_m, int | np.integer) or size_m < 20:
        raise InvalidParameterError(f"size_m must be an integer >= 20, got {size_m!r}")
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise InvalidParameterError(f"seed must be a non-negative integer, got {seed!r}")
    n = int(size_m)
    start, goal = (5, 5), (n - 5, n - 5)
    rng = np.random.default_rng(int(seed))
    for _ in range(_MAX_ATTEMPTS):
        inputs = _generate(n, rng, start, goal)
        if _reachable(_rough_impassable(inputs), start, goal):
            return inputs, start, goal
    raise InternalError(f"no passable layout for size_m={n}, seed={seed}")  # pragma: no cover


def _smoothstep(t: np.ndarray) -> np.ndarray:
    t = np.clip(t, 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


def _polyline_distance(rr: np.ndarray, cc: np.ndarray, pts: np.ndarray) -> np.ndarray:
    """Distance (cells) from every grid point to the polyline through ``pts``."""
    best = np.full(rr.shape, np.inf)
    for (r0, c0), (r1, c1) in itertools.pairwise(pts):
        dr, dc = r1 - r0, c1 - c0
        t = np.clip(((rr - r0) * dr + (cc - c0) * dc) / (dr * dr + dc * dc), 0.0, 1.0)
        np.minimum(best, np.hypot(rr - (r0 + t * dr), cc - (c0 + t * dc)), out=best)
    return best


def _generate(
    n: int, rng: np.random.Generator, start: tuple[int, int], goal: tuple[int, int]
) -> dict[str, np.ndarray]:
    """One candidate layout (see the module docstring)."""
    s = n / 50.0
    size = n / math.sqrt(s)  # feature sizes grow like √N, their count like N
    rr, cc = np.mgrid[0:n, 0:n].astype(np.float64)
    sr, sc_ = start
    gr, gc = goal
    near_ends = np.minimum(np.hypot(rr - sr, cc - sc_), np.hypot(rr - gr, cc - gc))

    # The reserved corridor: a quadratic Bézier from start to goal bent off the diagonal.
    side = rng.choice((-1.0, 1.0))
    bend = rng.uniform(0.45, 0.6) * n * side
    ctrl = np.array([n / 2 + bend / 2, n / 2 - bend / 2])
    t = np.linspace(0.0, 1.0, max(16, n // 2))[:, None]
    a, g = np.array(start, float), np.array(goal, float)
    curve = (1 - t) ** 2 * a + 2 * (1 - t) * t * ctrl + t**2 * g
    corridor = _polyline_distance(rr, cc, curve)
    half_width = 2.5 + 0.02 * n

    # The lake: an elliptic bowl near the diagonal, on the side away from the corridor.
    centre = np.array([n / 2, n / 2]) + rng.uniform(-0.1, 0.1) * n / math.sqrt(2) * np.ones(2)
    centre += -side * rng.uniform(0.02, 0.08) * n * np.array([1.0, -1.0]) / math.sqrt(2)
    radii = rng.uniform(0.08, 0.12, size=2) * n
    angle = rng.uniform(0.0, math.pi)
    for _ in range(30):
        u = (rr - centre[0]) * math.cos(angle) + (cc - centre[1]) * math.sin(angle)
        v = -(rr - centre[0]) * math.sin(angle) + (cc - centre[1]) * math.cos(angle)
        rho = np.hypot(u / radii[0], v / radii[1])
        bowl = _smoothstep((1.8 - rho) / 0.8)
        if not ((bowl > 0) & ((corridor <= half_width + 1) | (near_ends < 4))).any():
            break
        radii *= 0.9
    flat = _smoothstep((3.0 - rho) / 1.2)  # hills fade out around the lake

    # Hills: smooth Gaussians (max slope 0.607·h/σ), then steep mountains off the corridor.
    hills = np.zeros((n, n))
    for _ in range(round(7 * s)):
        sig = rng.uniform(0.07, 0.15) * size
        h = rng.uniform(0.08, 0.22) * sig / 0.607
        r0, c0 = rng.uniform(0, n, size=2)
        hills += h * np.exp(-((rr - r0) ** 2 + (cc - c0) ** 2) / (2 * sig * sig))
    placed = 0
    for _ in range(400):
        if placed >= 1 + round(s):
            break
        sig = rng.uniform(0.05, 0.08) * size
        r0, c0 = rng.uniform(0, n, size=2)
        d = np.hypot(rr - r0, cc - c0)
        foot = d < 3.0 * sig
        if (foot & ((corridor <= half_width) | (near_ends < 4) | (flat > 0))).any():
            continue
        h = rng.uniform(0.55, 0.85) * sig / 0.607
        hills += h * np.exp(-(d**2) / (2 * sig * sig))
        placed += 1
    elevation = 0.8 + hills * (1.0 - flat)

    # Rough patches: noisy ground, tapered at the rim.
    reserved = (corridor <= half_width + 1) | (near_ends < 4) | (rho < 2.0)
    rough = np.zeros((n, n), dtype=bool)
    placed = 0
    for _ in range(400):
        if placed >= 1 + round(s):
            break
        rad = rng.uniform(0.04, 0.07) * size + 2.0
        r0, c0 = rng.uniform(0, n, size=2)
        d = np.hypot(rr - r0, cc - c0)
        if ((d < rad + 2) & (reserved | rough)).any():
            continue
        taper = _smoothstep((rad - d) / (0.3 * rad))
        # Moguls: bumps of random height between flat cells, one cell apart. The
        # 3×3 σ is about 0.7 m (> T) while the paper's slope window mostly cancels
        # the pattern, so most of a patch is undulating yet passable. Never lower
        # than -0.3 m, so the ground stays above the water level.
        bumps = np.where((rr + cc) % 2 == 0, 2.0, 0.0) * rng.uniform(0.3, 1.1, size=(n, n))
        noise = np.maximum(bumps + rng.normal(0.0, 0.05, size=(n, n)), -0.3)
        elevation += taper * noise
        rough |= d < rad
        placed += 1
    elevation = elevation * (1.0 - bowl) - 0.2 * bowl

    # Tree blocks: rectangles; every other try near the diagonal (they force detours).
    trees = np.zeros((n, n), dtype=bool)
    blocked = reserved | rough
    placed, wanted = 0, 4 + 3 * round(s)
    for attempt in range(2000):
        if placed >= wanted:
            break
        h, w = (rng.uniform(0.07, 0.18, size=2) * size).round().astype(int) + 1
        if attempt % 2 == 0:
            along, off = rng.uniform(0.15, 0.85) * n, rng.uniform(-0.1, 0.1) * n
            r0 = int(along + off / math.sqrt(2) - h / 2)
            c0 = int(along - off / math.sqrt(2) - w / 2)
        else:
            r0, c0 = int(rng.integers(0, n - h)), int(rng.integers(0, n - w))
        if r0 < 0 or c0 < 0 or r0 + h > n or c0 + w > n:
            continue
        halo = blocked[max(r0 - 2, 0) : r0 + h + 2, max(c0 - 2, 0) : c0 + w + 2]
        if halo.any() or trees[max(r0 - 2, 0) : r0 + h + 2, max(c0 - 2, 0) : c0 + w + 2].any():
            continue
        trees[r0 : r0 + h, c0 : c0 + w] = True
        placed += 1

    # Surfaces: warped Voronoi zones (every class once, then weighted), a gravel track.
    k = 6 + 3 * round(s)
    seeds = rng.uniform(0, n, size=(k, 2))
    labels = np.concatenate(
        [rng.permutation(_ZONE_CODES), rng.choice(_ZONE_CODES, size=k - 6, p=_ZONE_WEIGHTS)]
    )
    amp, wave = 0.04 * n, 0.08 * n
    phase = rng.uniform(0, 2 * math.pi, size=2)
    wr = rr + amp * np.sin(cc / wave + phase[0])
    wc = cc + amp * np.sin(rr / wave + phase[1])
    dist = (wr[None] - seeds[:, 0, None, None]) ** 2 + (wc[None] - seeds[:, 1, None, None]) ** 2
    surface = labels[np.argmin(dist, axis=0)].astype(np.uint8)
    surface[corridor <= 1.5] = _TRACK_CODE
    water = elevation < PAPER_WATER_LEVEL_M
    surface[water] = WATER_CODE
    surface[trees] = OBSTACLE_CODE

    fr = np.full((n, n), np.nan)
    for cls in CostParams().surfaces:
        cells = surface == cls.code
        fr[cells] = rng.uniform(cls.fr_min, cls.fr_max, size=int(cells.sum()))
    return {
        "elevation": elevation,
        "surface": surface,
        "rolling_resistance": fr,
        "obstacles": trees,
    }


def _rough_impassable(inputs: dict[str, np.ndarray]) -> np.ndarray:
    """A conservative impassability estimate before the scenario's own layers are
    built: the core's paper slope (D2, 1 m cells) within 1 % of the gradeability
    limit, water or trees."""
    slope = Terrain(inputs["elevation"]).slope_percent
    steep = slope > CostParams().max_gradeability_percent - 1.0
    return steep | (inputs["surface"] == WATER_CODE) | inputs["obstacles"]


def _reachable(impassable: np.ndarray, start: tuple[int, int], goal: tuple[int, int]) -> bool:
    """Breadth-first search over 4-neighbours, which reach exactly what 8-neighbours
    with D4's corner rule reach (a diagonal step needs both orthogonal cells free)."""
    rows, cols = impassable.shape
    if impassable[start] or impassable[goal]:
        return False
    seen = np.zeros_like(impassable, dtype=bool)
    seen[start] = True
    queue = deque([start])
    while queue:
        r, c = queue.popleft()
        if (r, c) == goal:
            return True
        for nr, nc in ((r - 1, c), (r + 1, c), (r, c - 1), (r, c + 1)):
            if 0 <= nr < rows and 0 <= nc < cols and not seen[nr, nc] and not impassable[nr, nc]:
                seen[nr, nc] = True
                queue.append((nr, nc))
    return False


def layer_fractions(terrain: Terrain) -> dict[str, float]:
    """Fraction of the map's cells in each layer class.

    Keys: ``impassable``, ``water``, ``obstacle``, ``too_steep`` (slope above the
    max gradeability), ``undulating``, then each surface class name of
    ``terrain.params.surfaces``. Classes overlap (a steep sand cell counts twice).
    """
    p = terrain.params
    surface = terrain.surface
    water = surface == WATER_CODE
    if p.water_level_m is not None:
        water = water | (terrain.elevation < p.water_level_m)
    fractions = {
        "impassable": float(terrain.impassable.mean()),
        "water": float(water.mean()),
        "obstacle": float((surface == OBSTACLE_CODE).mean()),
        "too_steep": float((terrain.slope_percent > p.max_gradeability_percent).mean()),
        "undulating": float(terrain.undulating.mean()),
    }
    for cls in p.surfaces:
        fractions[cls.name] = float((surface == cls.code).mean())
    return fractions


def scenarios_markdown(sizes: tuple[int, ...] = (50, 100, 200), seed: int = 0) -> str:
    """The table of :func:`layer_fractions` for the paper maps, as Markdown (docs/scenarios.md)."""
    maps = [paper(size, seed=seed) for size in sizes]
    fr = [layer_fractions(m.terrain) for m in maps]
    head = "| layer | " + " | ".join(f"{m.size_m} m" for m in maps) + " |"
    rule = "| --- |" + " ---: |" * len(maps)
    rows = [f"| {k} | " + " | ".join(f"{f[k]:.2%}" for f in fr) + " |" for k in fr[0]]
    return "\n".join([head, rule, *rows])

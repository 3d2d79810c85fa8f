"""`offroad.tiled.plan`: planning on a layers file that does not fit in memory.

- ``mode="exact"``: the tiled Dijkstra of :mod:`offroad.tiled.search` over the whole
  map, under the memory budget: the yardstick (its J equals the in-memory `optimal`'s).
- ``mode="corridor"`` (the default): coarse to fine. The coarse rate grid
  (:mod:`offroad.tiled.coarse`, read block by block) is searched exactly
  (`plan_on_costmap`), then the exact tiled search runs only in a band of coarse blocks
  around the coarse route (2 blocks either side); the band is doubled while that lowers
  J by more than `widen_gain` (0.5 %; at most `max_widen` times). Its `lower_bound` is what it proves cheaply: the least
  per-metre rate of the map times the straight distance (every move pays at least that
  rate over its length); its quality is measured against ``mode="exact"``.

Both return a `PlanResult` whose `cost_j`, `terrain_cost` and `risk` are re-summed
along the path window by window (`offroad.evaluate_cells`), independently of the
search's labels (`search_cost`).
"""

from __future__ import annotations

import contextlib
import math
import os
import sys
import time
from typing import Any, Literal

import numpy as np

from offroad import _core
from offroad.config import Vehicle
from offroad.errors import (
    GoalBlockedError,
    InvalidInputError,
    InvalidParameterError,
    NoPathError,
    StartBlockedError,
)
from offroad.planning import PlanResult, options_from, path_length_m, plan_on_costmap
from offroad.tiled.coarse import (
    Coarse,
    CoarseSums,
    coarse_grid,
    coarse_sums,
    default_factor,
    dilate,
    sidecar_path,
)
from offroad.tiled.layerfile import LayerFile
from offroad.tiled.search import RING, Region, Tiling, Windows, bar, tiled_dijkstra

__all__ = ["MODES", "plan"]

#: The modes of :func:`plan`.
MODES = ("corridor", "exact")
#: Bytes a visit needs per window cell: the layers (41) and the core's flood (about 60),
#: checked against the 30 % of `memory_gb` the caches get.
_BYTES_PER_WINDOW_CELL = 110
#: Bytes of a tile's state per cell (cost float64, direction uint8).
_STATE_BYTES = 9
#: The corridor is widened again only while that lowers J by more than this fraction (a
#: quarter of the 2 % the corridor is held to; on 32768², 0.1 % took a fourth band, 2x the
#: time, for the last 0.37 %).
WIDEN_GAIN = 5e-3
#: The corridor's default tile side.
CORRIDOR_TILE_PX = 256
#: The corridor's first half-width, in coarse blocks either side of the coarse route.
CORRIDOR_HALF_BLOCKS = 2


def _cell(name: str, value: Any, shape: tuple[int, int]) -> tuple[int, int]:
    try:
        r, c = (int(v) for v in value)
    except (TypeError, ValueError):
        raise InvalidInputError(
            f"{name} must be a (row, col) pair of integers, got {value!r}"
        ) from None
    if not (0 <= r < shape[0] and 0 <= c < shape[1]):
        raise InvalidInputError(
            f"{name} {(r, c)} is outside the map of {shape[0]} rows x {shape[1]} columns"
        )
    return r, c


def _tile_px(value: int | None, budget: int, shape: tuple[int, int]) -> int:
    """The tile side: given, or the largest power of two up to 1024 whose visit fits."""
    if value is not None:
        if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 8:
            raise InvalidParameterError(f"tile_px must be an integer >= 8, got {value!r}")
        t = int(value)
    else:
        t = 1024
        while t > 64 and _needs(t) > budget:
            t //= 2
        t = min(t, max(64, 1 << math.ceil(math.log2(max(shape)))))
    if _needs(t) > budget:
        raise InvalidParameterError(
            f"memory_gb is too small for tiles of {t} cells (a visit needs about "
            f"{_needs(t) / 2**30:.2f} GB): give a larger memory_gb or a smaller tile_px"
        )
    return t


def _needs(t: int) -> int:
    """Bytes of one visit: its window, the flood, and the nine states it touches (x 4/3)."""
    w = (t + 2 * RING) ** 2
    return int(w * _BYTES_PER_WINDOW_CELL + 12 * t * t * _STATE_BYTES * 1.5)


def _resum(
    layers: LayerFile, cells: np.ndarray, risk_weight: float, vehicle: Vehicle
) -> tuple[float, float, float]:
    """(J, terrain cost, risk) of the path, evaluated window by window."""
    rows, cols = layers.shape
    j = terrain = risk = 0.0
    # Small chunks: a chunk's window is its bounding box (a diagonal of n cells reads n²).
    chunk = 128
    for i in range(0, len(cells) - 1, chunk):
        part = cells[i : i + chunk + 1]
        r0, c0 = part.min(axis=0) - RING
        r1, c1 = part.max(axis=0) + RING + 1
        r0, c0, r1, c1 = max(int(r0), 0), max(int(c0), 0), min(int(r1), rows), min(int(c1), cols)
        w = layers.window((r0, r1), (c0, c1), np.zeros((r1 - r0, c1 - c0), dtype=bool))
        local = np.ascontiguousarray(part - np.array([r0, c0]))
        m = _core.evaluate_cells(w, local, vehicle, float(risk_weight))
        j, terrain, risk = j + m["cost_j"], terrain + m["terrain_cost"], risk + m["risk"]
    return j, terrain, risk


def plan(
    layers_path: str | os.PathLike[str],
    start: tuple[int, int],
    goal: tuple[int, int],
    mode: Literal["corridor", "exact"] = "corridor",
    memory_gb: float = 2.0,
    *,
    tile_px: int | None = None,
    coarse_factor: int | None = None,
    max_widen: int = 3,
    widen_gain: float = WIDEN_GAIN,
    vehicle: Vehicle | None = None,
    progress: bool | None = None,
    **options: Any,
) -> PlanResult:
    """Plans from `start` to `goal` ((row, col) cells) on the layers file of
    `offroad.tiled.build_layers`, holding at most about `memory_gb` of it in memory
    (see the module notes). `options` are `PlanOptions` fields of the graph
    (`risk_weight`, `optimal_neighbourhood`) and limits; `inflate_by_vehicle` is not
    supported tile by tile. `progress` (default: stderr is a terminal) prints the
    visits on stderr. The corridor's band is doubled (at most `max_widen` times) while a
    doubling lowers J by more than `widen_gain` (a fraction: 0.005 = 0.5 %).
    """
    if mode not in MODES:
        raise InvalidParameterError(f"mode must be one of {', '.join(MODES)}, got {mode!r}")
    try:
        gb = float(memory_gb)
    except (TypeError, ValueError):
        gb = float("nan")
    if not (math.isfinite(gb) and gb > 0):
        raise InvalidParameterError(f"memory_gb must be a number > 0, got {memory_gb!r}")
    if isinstance(max_widen, bool) or not isinstance(max_widen, int) or max_widen < 0:
        raise InvalidParameterError(f"max_widen must be an integer >= 0, got {max_widen!r}")
    try:
        gain = float(widen_gain)
    except (TypeError, ValueError):
        gain = float("nan")
    if isinstance(widen_gain, bool) or not (0 <= gain < 1):
        raise InvalidParameterError(f"widen_gain must be a number in [0, 1), got {widen_gain!r}")
    vehicle = Vehicle() if vehicle is None else vehicle
    opts = options_from("optimal", vehicle, options)
    if opts.inflate_by_vehicle:
        raise InvalidParameterError(
            "inflate_by_vehicle is not supported by the tiled planner (the footprint reaches "
            "across tiles): block the footprint in the obstacles before building the layers"
        )
    _core.validate_plan_options(opts)
    show = sys.stderr.isatty() if progress is None else bool(progress)
    clock = time.perf_counter()
    total = int(gb * 2**30)
    # 30 % for GDAL's decoded blocks, 30 % for the layer windows and tile states,
    # the rest for a visit's flood, its outputs and Python.
    with LayerFile(layers_path, cache_mb=int(0.3 * total) >> 20) as layers:
        shape = layers.shape
        a, b = _cell("start", start, shape), _cell("goal", goal, shape)
        for name, c in (("start", a), ("goal", b)):
            cell = layers.read((c[0], c[0] + 1), (c[1], c[1] + 1), ("impassable",))["impassable"]
            if cell[0, 0] != 0:
                error = StartBlockedError if name == "start" else GoalBlockedError
                raise error(f"{name} {c} is on an impassable cell")
        budget = int(0.3 * total)
        # The corridor is thin: small tiles read little beyond it (measured on 4096²:
        # 7 s with 256² tiles, 18 s with 1024²); the exact search covers the map and
        # pays less per cell on large ones.
        tiles = (
            tile_px
            if tile_px is not None or mode == "exact"
            else min(CORRIDOR_TILE_PX, _tile_px(None, budget, shape))
        )
        tiling = Tiling(shape, _tile_px(tiles, budget, shape))
        report = bar if show else None
        if mode == "exact":
            out = tiled_dijkstra(layers, tiling, (a, b), Region(), opts, vehicle, budget, report)
            lower = None
        else:
            out, lower = _corridor(
                layers,
                tiling,
                (a, b),
                opts,
                vehicle,
                budget,
                report,
                coarse_factor,
                (max_widen, gain),
            )
        if show:
            sys.stderr.write("\n")
        j, terrain, risk = _resum(layers, out.cells, opts.risk_weight, vehicle)
        bound = min(out.cost, j) if lower is None else min(lower, j)
        xy = layers.cell_to_xy(out.cells)
        length = path_length_m(out.cells, layers.cell_size_m)
    return PlanResult(
        planner=f"tiled-{mode}",
        cells=out.cells,
        xy=xy,
        length_m=length,
        search_nodes=out.settled,
        forward_nodes=out.settled,
        backward_nodes=0,
        pushes=0,
        reopenings=0,
        search_time_ms=(time.perf_counter() - clock) * 1e3,
        cost_j=j,
        terrain_cost=terrain,
        risk=risk,
        search_cost=out.cost,
        meeting_cell=None,
        closed_by=None,
        lower_bound=bound,
        gap_bound=(j / bound - 1.0) if bound > 0 else None,
        options=opts,
        times_ms={"search": out.seconds * 1e3},
    )


def _coarse(layers: LayerFile, f: int, risk_weight: float) -> Coarse:
    """The coarse grid: from the sums beside the layers when they match (this file,
    this factor, the potential when it is weighed), else read block by block."""
    side = sidecar_path(layers.path)
    sums = CoarseSums.load(side, layers.identity, layers.shape)
    weighed = risk_weight != 0
    if sums is not None and sums.factor == f and (not weighed or sums.potential_sum is not None):
        return sums.coarse(risk_weight)
    if f != default_factor(layers.shape):
        return coarse_grid(layers, f, risk_weight)
    # The default factor on a file without its sums (an older build, or a copy): read
    # once, and kept beside the file for the next query when its directory is writable.
    sums = coarse_sums(layers, f)
    with contextlib.suppress(OSError):
        sums.save(side, layers.identity)
    return sums.coarse(risk_weight)


def _corridor(layers, tiling, ends, opts, vehicle, budget, report, factor, widening):  # type: ignore[no-untyped-def]
    """The coarse route, then the exact search in a band of coarse blocks around it,
    widened (doubled) while J drops; `widening` is (max_widen, widen_gain)."""
    max_widen, widen_gain = widening
    f = int(factor) if factor is not None else default_factor(layers.shape)
    if f < 1:
        raise InvalidParameterError(f"coarse_factor must be >= 1, got {factor!r}")
    coarse = _coarse(layers, f, opts.risk_weight)
    (a, b) = ends
    rate = coarse.rate.copy()
    for r, c in ends:  # the coarse cells of the ends stay open
        if not np.isfinite(rate[r // f, c // f]):
            rate[r // f, c // f] = max(coarse.min_rate, 1e-12)
    dx, dy = layers.cell_size_m
    route_blocks = np.zeros(rate.shape, dtype=bool)
    try:
        route = plan_on_costmap(
            rate, (a[0] // f, a[1] // f), (b[0] // f, b[1] // f), corner_cutting=True,
            cell_size_m=(dx * f, dy * f), record_closed=False,
        ).cells  # fmt: skip
        route_blocks[route[:, 0], route[:, 1]] = True
    except NoPathError:
        route_blocks[:] = True
    # The widening runs share the windows they read (the states are each run's own).
    windows = Windows(layers, tiling, budget - budget // 3)
    best = None
    half = CORRIDOR_HALF_BLOCKS
    runs = 0
    while True:
        region = Region(dilate(route_blocks, half), f)
        try:
            out = tiled_dijkstra(
                layers, tiling, ends, region, opts, vehicle, budget, report, windows
            )
        except NoPathError:
            if region.everything:
                raise
            half *= 2
            continue
        runs += 1
        improved = best is None or out.cost < best.cost * (1 - widen_gain)
        if best is None or out.cost < best.cost:
            best = out
        if not improved or region.everything or runs > max_widen:
            break
        half *= 2
    lower = coarse.min_rate * math.hypot((b[0] - a[0]) * dy, (b[1] - a[1]) * dx)
    return best, lower

"""Random cost rasters, exact reference graphs and the peer path finders (bench_planners.py).

Cost models (the move a → b, d = 1 straight or √2 diagonal, in cells):

- `avg`: d·(c_a + c_b)/2 — offroad `plan_on_costmap`, scikit-image `MCP_Geometric`;
- `dest`: d·c_b — offroad `optimal` on a flat Terrain (D4 with θ = 0: P_surface(b)·d),
  and tcod's `AStar` (cost of the entered cell times the diagonal multiplier);
- `flat`: c_b for every move — pyastar2d (diagonals charged like straight moves).

Each model exists with corner cutting (a diagonal needs only its end cell open:
scikit-image, tcod, pyastar2d, `plan_on_costmap(corner_cutting=True)`) and
without (both orthogonal cells open too: offroad's D4 rule). `dijkstra_cost`
solves any of them exactly with `scipy.sparse.csgraph.dijkstra` on a CSR graph.
"""

from __future__ import annotations

import math
import time

import numpy as np

MOVES = [(-1, -1), (-1, 0), (-1, 1), (0, -1), (0, 1), (1, -1), (1, 0), (1, 1)]


def make_raster(n: int, seed: int, blocked_fraction: float = 0.1) -> np.ndarray:
    """An n×n cost raster: float32-exact costs in [1, 10], ~10 % inf, corners open.

    The 2×2 corner blocks are opened, and the raster is redrawn (seed + 1, …)
    until start and goal share a 4-connected open component, so that every
    model (with or without corner cutting) has a path.
    """
    from scipy import ndimage

    for attempt in range(100):
        rng = np.random.default_rng(seed + 7919 * attempt)
        cost = rng.uniform(1.0, 10.0, (n, n)).astype(np.float32).astype(np.float64)
        cost[rng.random((n, n)) < blocked_fraction] = np.inf
        cost[:2, :2] = cost[-2:, -2:] = 1.0
        labels, _ = ndimage.label(np.isfinite(cost))
        if labels[0, 0] == labels[-1, -1]:
            return cost
    raise RuntimeError("no connected raster in 100 draws")


def build_csr(cost: np.ndarray, model: str, corner_cutting: bool):
    """The directed 8-neighbour graph of `cost` under `model` as a scipy CSR matrix."""
    from scipy.sparse import csr_matrix

    rows, cols = cost.shape
    n = rows * cols
    open_ = np.isfinite(cost)
    weights = np.full((rows, cols, 8), np.inf)
    for k, (dr, dc) in enumerate(MOVES):
        rs = slice(max(0, -dr), rows - max(0, dr))
        cs = slice(max(0, -dc), cols - max(0, dc))
        rd = slice(rs.start + dr, rs.stop + dr)
        cd = slice(cs.start + dc, cs.stop + dc)
        ok = open_[rs, cs] & open_[rd, cd]
        diagonal = dr != 0 and dc != 0
        if diagonal and not corner_cutting:
            ok &= open_[rd, cs] & open_[rs, cd]
        d = math.sqrt(2.0) if diagonal else 1.0
        a, b = cost[rs, cs], cost[rd, cd]
        if model == "avg":
            w = d * ((a + b) / 2.0)
        elif model == "dest":
            w = b * d
        elif model == "flat":
            w = b.copy()
        else:
            raise ValueError(f"unknown model {model}")
        weights[rs, cs, k] = np.where(ok, w, np.inf)
    valid = np.isfinite(weights).reshape(n, 8)
    base = np.arange(n, dtype=np.int64)[:, None]
    offsets = np.array([dr * cols + dc for dr, dc in MOVES], dtype=np.int64)[None, :]
    data = weights.reshape(n, 8)[valid]
    del weights
    indices = (base + offsets)[valid].astype(np.int32)
    indptr = np.concatenate([[0], np.cumsum(valid.sum(axis=1))]).astype(np.int64)
    return csr_matrix((data, indices, indptr), shape=(n, n))


def dijkstra_cost(graph, source: int, target: int) -> tuple[float, float, int]:
    """Exact distance source → target, query time (ms), nodes settled."""
    from scipy.sparse.csgraph import dijkstra

    t0 = time.perf_counter()
    dist = dijkstra(graph, directed=True, indices=source)
    ms = (time.perf_counter() - t0) * 1e3
    return float(dist[target]), ms, int(np.count_nonzero(np.isfinite(dist)))


def path_cost(cost: np.ndarray, cells: np.ndarray, model: str) -> float:
    """The cost of a cell path (n×2, start first) under `model`, in float64."""
    cells = np.asarray(cells, dtype=np.int64)
    a = cost[cells[:-1, 0], cells[:-1, 1]]
    b = cost[cells[1:, 0], cells[1:, 1]]
    step = np.abs(np.diff(cells, axis=0))
    if np.any(step.max(axis=1) != 1):
        raise ValueError("path has a move that is not to one of the 8 neighbours")
    d = np.where(step.sum(axis=1) == 2, math.sqrt(2.0), 1.0)
    if model == "avg":
        return float(np.sum(d * ((a + b) / 2.0)))
    if model == "dest":
        return float(np.sum(b * d))
    if model == "flat":
        return float(np.sum(b))
    raise ValueError(f"unknown model {model}")


def run_skimage(cost: np.ndarray, start: tuple[int, int], goal: tuple[int, int]) -> dict:
    """scikit-image `MCP_Geometric` (fully connected: cuts corners), model `avg`."""
    from skimage.graph import MCP_Geometric

    t0 = time.perf_counter()
    mcp = MCP_Geometric(cost, fully_connected=True)
    cum, _ = mcp.find_costs([start], [goal])
    path = np.array(mcp.traceback(goal))
    ms = (time.perf_counter() - t0) * 1e3
    return {
        "ms": ms,
        "cost": float(cum[goal]),
        "path_cost": path_cost(cost, path, "avg"),
        "reached": int(np.count_nonzero(np.isfinite(cum))),
    }


def run_tcod(cost32_zero_blocked: np.ndarray, cost: np.ndarray, start, goal) -> dict:
    """tcod's libtcod `AStar` (float32 costs, 0 = blocked, diagonal ×√2), model `dest`."""
    import tcod.path

    t0 = time.perf_counter()
    astar = tcod.path.AStar(cost32_zero_blocked, diagonal=math.sqrt(2.0))
    steps = astar.get_path(start[0], start[1], goal[0], goal[1])
    ms = (time.perf_counter() - t0) * 1e3
    cells = np.array([start, *steps])
    return {"ms": ms, "cost": path_cost(cost, cells, "dest"), "cells": len(cells)}


def run_pyastar2d(cost32_inf_blocked: np.ndarray, cost: np.ndarray, start, goal) -> dict:
    """pyastar2d (float32 weights ≥ 1, inf = blocked, diagonals allowed), model `flat`."""
    import pyastar2d

    t0 = time.perf_counter()
    path = pyastar2d.astar_path(cost32_inf_blocked, start, goal, allow_diagonal=True)
    ms = (time.perf_counter() - t0) * 1e3
    return {"ms": ms, "cost": path_cost(cost, path, "flat"), "cells": len(path)}


def corner_cut(cells: np.ndarray, cost: np.ndarray) -> int:
    """How many diagonal moves of a path pass a blocked orthogonal cell."""
    cells = np.asarray(cells, dtype=np.int64)
    a, b = cells[:-1], cells[1:]
    diag = np.all(a != b, axis=1)
    s1 = ~np.isfinite(cost[a[diag, 0], b[diag, 1]])
    s2 = ~np.isfinite(cost[b[diag, 0], a[diag, 1]])
    return int(np.count_nonzero(s1 | s2))

"""The exact tiled search: Dijkstra over a layers file larger than memory, one tile at
a time (label-correcting over tiles, the pattern of tiled Priority-Flood).

Each tile keeps its state on disk: the cost so far of every cell (float64), the
step toward the start it came by (uint8: 0 none, 255 the start, else the direction
code + 1) and which costs other tiles lowered since its last visit. A *visit* of a
tile reads the tile with a ring of `REACH` cells of its neighbours (every move and
every cell a move crosses lies within 2 cells) plus one more ring for the slope
window of the heading limits, blocked; it floods that window from the tile's lowered
costs, every other known cost in the window bounding the flood (a cell is settled
again only when found cheaper: the core's exact engine, `_core.flood_window`), keeps
every cost it lowered, and hands the lowered costs of the ring to the neighbours
they belong to, which become pending with the least of them as their key. The
pending tiles are visited least key first; the search ends when the least key is at
least the goal's cost, since a path through a pending cell costs at least its key.
At the end every move of the graph is relaxed from the final cost of the cell it
starts in (each lies inside the window of that cell's tile, and a cell's tile visits
it whenever its cost drops), so the goal's cost is the exact optimum of the map.

Memory: the layer windows and the tile states are kept in an LRU cache bounded by
`budget_bytes`; what falls out is written back to disk (states) or read again
(layers).
"""

from __future__ import annotations

import heapq
import sys
import tempfile
import time
from collections import OrderedDict
from collections.abc import Callable
from dataclasses import dataclass, replace
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np

from offroad import _core
from offroad.errors import InvalidParameterError, NoPathError, TooLargeError
from offroad.tiled.layerfile import LayerFile, WindowTerrain

__all__ = ["REACH", "Outcome", "Region", "Tiling", "Windows", "tiled_dijkstra"]

#: The reach of a move (the 5×5 ring): the ring of neighbour cells a visit searches.
REACH = 2
#: One more ring, blocked, so the slope window of every searched cell is whole.
RING = REACH + 1
#: Direction byte of the start cell (0 = not reached, k + 1 = direction code k).
ROOT = 255


@dataclass(frozen=True)
class Tiling:
    """A map of `shape` cut into square tiles of `tile_px` cells."""

    shape: tuple[int, int]
    tile_px: int

    @property
    def grid(self) -> tuple[int, int]:
        """Tiles per column and per row."""
        t = self.tile_px
        return (-(-self.shape[0] // t), -(-self.shape[1] // t))

    def bounds(self, tile: tuple[int, int]) -> tuple[int, int, int, int]:
        """Rows [r0, r1) and cols [c0, c1) of a tile."""
        t = self.tile_px
        r0, c0 = tile[0] * t, tile[1] * t
        return r0, min(r0 + t, self.shape[0]), c0, min(c0 + t, self.shape[1])

    def tile_of(self, cell: tuple[int, int]) -> tuple[int, int]:
        """The tile holding a cell."""
        return (cell[0] // self.tile_px, cell[1] // self.tile_px)


class _Lru:
    """Objects by key, evicting the least recently used beyond a byte budget."""

    def __init__(
        self, budget: int, size: Callable[[Any], int], evict: Callable[[Any, Any], None]
    ) -> None:
        self._items: OrderedDict[Any, Any] = OrderedDict()
        self._budget, self._size, self._evict = budget, size, evict
        self.bytes = 0

    def get(self, key: Any, make: Callable[[], Any]) -> Any:
        if key in self._items:
            self._items.move_to_end(key)
            return self._items[key]
        value = make()
        self._items[key] = value
        self.bytes += self._size(value)
        while self.bytes > self._budget and len(self._items) > 1:
            old_key, old = self._items.popitem(last=False)
            self.bytes -= self._size(old)
            self._evict(old_key, old)
        return value

    def items(self) -> list[tuple[Any, Any]]:
        return list(self._items.items())


#: Bytes per cell of a spilled state file (cost float64, code uint8, fresh bool).
_STATE_FILE_BYTES = 10

#: A tile's state: the cost so far of each cell, the direction byte it came by, and
#: whether its cost was lowered by another tile's visit since this tile's last one.
State = tuple[np.ndarray, np.ndarray, np.ndarray]


class _States:
    """Per-tile states (:data:`State`), spilled to `.npz` files in a work directory."""

    def __init__(self, tiling: Tiling, budget: int, workdir: Path) -> None:
        self.tiling, self.dir = tiling, workdir
        self.dirty: set[tuple[int, int]] = set()
        self.cache = _Lru(budget, lambda s: sum(a.nbytes for a in s), self._spill)

    def _file(self, tile: tuple[int, int]) -> Path:
        return self.dir / f"state_{tile[0]}_{tile[1]}.npz"

    def _spill(self, tile: tuple[int, int], state: State) -> None:
        if tile in self.dirty:
            try:
                np.savez(self._file(tile), cost=state[0], code=state[1], fresh=state[2])
            except OSError as exc:
                rows, cols = self.tiling.shape
                need = rows * cols * _STATE_FILE_BYTES
                size = f"{need / 2**30:.1f} GB" if need >= 2**30 else f"{need / 2**20:.0f} MB"
                raise TooLargeError(
                    f"cannot keep the search's tile states in {self.dir} ({exc}); a search of "
                    f"the whole map needs up to {size} there: free disk space or "
                    "point TMPDIR at a larger disk"
                ) from None
            self.dirty.discard(tile)

    def _load(self, tile: tuple[int, int]) -> State:
        f = self._file(tile)
        if f.exists():
            with np.load(f) as z:
                return z["cost"], z["code"], z["fresh"]
        r0, r1, c0, c1 = self.tiling.bounds(tile)
        shape = (r1 - r0, c1 - c0)
        return np.full(shape, np.inf), np.zeros(shape, np.uint8), np.zeros(shape, dtype=bool)

    def get(self, tile: tuple[int, int]) -> State:
        return self.cache.get(tile, lambda: self._load(tile))


@dataclass
class Outcome:
    """What a tiled search found: the goal's cost, the path, the work done."""

    cost: float
    cells: np.ndarray
    settled: int
    visits: int
    tiles_visited: int
    seconds: float


def _window(tiling: Tiling, tile: tuple[int, int]) -> tuple[int, int, int, int]:
    r0, r1, c0, c1 = tiling.bounds(tile)
    rows, cols = tiling.shape
    return max(r0 - RING, 0), min(r1 + RING, rows), max(c0 - RING, 0), min(c1 + RING, cols)


@dataclass(frozen=True)
class Region:
    """The cells a search may enter: those whose `factor` × `factor` block is set in
    `blocks` (a boolean raster of blocks), or every cell when `blocks` is None."""

    blocks: np.ndarray | None = None
    factor: int = 1

    def allows(self, rr: np.ndarray, cc: np.ndarray) -> np.ndarray:
        """Whether cells (broadcast row and column indices) are in the region."""
        if self.blocks is None:
            return np.ones(np.broadcast(rr, cc).shape, dtype=bool)
        return np.asarray(self.blocks[rr // self.factor, cc // self.factor])

    @property
    def everything(self) -> bool:
        """True when the region holds every cell."""
        return self.blocks is None or bool(self.blocks.all())


def _blocked(tiling: Tiling, tile: tuple[int, int], region: Region) -> np.ndarray:
    """The window's cells a visit must not enter: the outer ring and the cells outside
    the region."""
    r0, r1, c0, c1 = tiling.bounds(tile)
    w0, w1, v0, v1 = _window(tiling, tile)
    rr = np.arange(w0, w1)[:, None]
    cc = np.arange(v0, v1)[None, :]
    dist = np.maximum(
        np.maximum(r0 - rr, rr - (r1 - 1)).clip(0), np.maximum(c0 - cc, cc - (c1 - 1)).clip(0)
    )
    return np.asarray((dist > REACH) | ~region.allows(rr, cc))


class Windows:
    """The layer windows of visited tiles as read from the file (no region applied),
    kept in an LRU cache of `budget` bytes that the searches of one plan share."""

    def __init__(self, layers: LayerFile, tiling: Tiling, budget: int) -> None:
        self.layers, self.tiling = layers, tiling
        self._cache = _Lru(budget, WindowTerrain.nbytes, lambda k, v: None)

    def _read(self, tile: tuple[int, int]) -> WindowTerrain:
        w0, w1, v0, v1 = _window(self.tiling, tile)
        return self.layers.window((w0, w1), (v0, v1), np.zeros((w1 - w0, v1 - v0), dtype=bool))

    def terrain(self, tile: tuple[int, int], region: Region) -> WindowTerrain:
        """The tile's window with the outer ring and the cells outside `region` blocked."""
        raw: WindowTerrain = self._cache.get(tile, partial(self._read, tile))
        blocked = _blocked(self.tiling, tile, region)
        return replace(raw, impassable=np.ascontiguousarray(raw.impassable | blocked))


def tiled_dijkstra(
    layers: LayerFile,
    tiling: Tiling,
    ends: tuple[tuple[int, int], tuple[int, int]],
    region: Region,
    opts: Any,
    vehicle: Any,
    budget_bytes: int,
    progress: Callable[[int, int, float], None] | None = None,
    windows: Windows | None = None,
) -> Outcome:
    """The exact least-cost path from `ends[0]` to `ends[1]` through the cells of
    `region`, the tile states in a third of `budget_bytes` and the layer windows in
    `windows` (else in the rest of it). Raises `NoPathError`."""
    clock = time.perf_counter()
    start, goal = ends
    with tempfile.TemporaryDirectory(prefix="offroad-tiled-") as work:
        # A third of the budget for the states, the rest for the layer windows.
        states = _States(tiling, budget_bytes // 3, Path(work))
        if windows is None:
            windows = Windows(layers, tiling, budget_bytes - budget_bytes // 3)
        cost0, code0, fresh0 = states.get(tiling.tile_of(start))
        s0 = tiling.bounds(tiling.tile_of(start))
        cost0[start[0] - s0[0], start[1] - s0[2]] = 0.0
        code0[start[0] - s0[0], start[1] - s0[2]] = ROOT
        fresh0[start[0] - s0[0], start[1] - s0[2]] = True
        states.dirty.add(tiling.tile_of(start))
        best = np.inf
        pending: dict[tuple[int, int], float] = {tiling.tile_of(start): 0.0}
        heap = [(0.0, tiling.tile_of(start))]
        settled = visits = 0
        seen: set[tuple[int, int]] = set()
        steps: list[tuple[int, int]] = []
        while heap:
            key, tile = heapq.heappop(heap)
            if pending.get(tile) != key:
                continue
            if key >= best:
                break
            del pending[tile]
            visits += 1
            seen.add(tile)
            w0, w1, v0, v1 = _window(tiling, tile)
            terrain = windows.terrain(tile, region)
            labels = np.full((w1 - w0, v1 - v0), np.inf)
            roots = np.zeros((w1 - w0, v1 - v0), dtype=bool)
            parts = _overlaps(tiling, (w0, w1, v0, v1))
            for other, (sr, sc, wr, wc) in parts:
                state = states.get(other)
                labels[wr, wc] = state[0][sr, sc]
                if other == tile:
                    # The flood starts from the costs others lowered since the last visit;
                    # every other known cost only bounds it.
                    roots[wr, wc] = state[2][sr, sc]
                    state[2][sr, sc] = False
                    states.dirty.add(other)
            labels[terrain.impassable] = np.inf
            labels[labels >= best] = np.inf
            roots &= np.isfinite(labels)
            if not roots.any():
                continue
            raw = _core.flood_window(
                terrain, labels, roots, None if np.isinf(best) else float(best), opts, vehicle
            )
            steps = [(int(a), int(b)) for a, b in raw["steps"]]
            settled += int(raw["settled"])
            new, code = raw["cost"], raw["direction"]
            better = new < labels
            for other, (sr, sc, wr, wc) in parts:
                lower = better[wr, wc]
                if not lower.any():
                    continue
                c, d, fresh = states.get(other)
                c[sr, sc] = np.where(lower, new[wr, wc], c[sr, sc])
                d[sr, sc] = np.where(lower, code[wr, wc].astype(np.uint16) + 1, d[sr, sc]).astype(
                    np.uint8
                )
                states.dirty.add(other)
                if other != tile:
                    fresh[sr, sc] |= lower
                    k = float(new[wr, wc][lower].min())
                    if k < pending.get(other, np.inf):
                        pending[other] = k
                        heapq.heappush(heap, (k, other))
            g = tiling.bounds(tiling.tile_of(goal))
            best = float(states.get(tiling.tile_of(goal))[0][goal[0] - g[0], goal[1] - g[2]])
            if progress is not None:
                progress(visits, len(seen), best)
        if not np.isfinite(best):
            raise NoPathError(
                f"no path from {start} to {goal}: the tiled search exhausted every reachable cell"
            )
        cells = _trace(states, tiling, goal, steps)
        return Outcome(best, cells, settled, visits, len(seen), time.perf_counter() - clock)


def _overlaps(
    tiling: Tiling, window: tuple[int, int, int, int]
) -> list[tuple[tuple[int, int], tuple[slice, slice, slice, slice]]]:
    """Each tile overlapping `window` with the slices of the overlap in the tile's state
    and in the window."""
    w0, w1, v0, v1 = window
    t = tiling.tile_px
    out = []
    for ti in range(w0 // t, (w1 - 1) // t + 1):
        for tj in range(v0 // t, (v1 - 1) // t + 1):
            r0, r1, c0, c1 = tiling.bounds((ti, tj))
            a0, a1, b0, b1 = max(r0, w0), min(r1, w1), max(c0, v0), min(c1, v1)
            out.append(
                (
                    (ti, tj),
                    (
                        slice(a0 - r0, a1 - r0),
                        slice(b0 - c0, b1 - c0),
                        slice(a0 - w0, a1 - w0),
                        slice(b0 - v0, b1 - v0),
                    ),
                )
            )
    return out


def _trace(
    states: _States, tiling: Tiling, goal: tuple[int, int], steps: list[tuple[int, int]]
) -> np.ndarray:
    """The path from the start to `goal` along the stored directions."""
    out = [goal]
    r, c = goal
    limit = tiling.shape[0] * tiling.shape[1]
    while len(out) <= limit:
        r0, _, c0, _ = tiling.bounds(tiling.tile_of((r, c)))
        code = int(states.get(tiling.tile_of((r, c)))[1][r - r0, c - c0])
        if code == ROOT:
            return np.asarray(out[::-1], dtype=np.int64)
        if code == 0:
            break
        dr, dc = steps[code - 1]
        r, c = r + dr, c + dc
        out.append((r, c))
    raise InvalidParameterError(
        "internal error: the stored directions do not lead back to the start"
    )


def bar(visits: int, tiles: int, best: float) -> None:
    """A one-line progress report on stderr."""
    j = "-" if not np.isfinite(best) else f"{best:.6g}"
    sys.stderr.write(f"\rtiled search: {visits} visits, {tiles} tiles, J {j}   ")
    sys.stderr.flush()

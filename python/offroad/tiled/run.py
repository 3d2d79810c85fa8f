"""Running the tiled build: on dask's local threaded scheduler, or on a
:class:`dask.distributed.Client` (a ``LocalCluster`` or a real cluster).

- **threads** (``client=None``): :func:`dask.array.store` streams the blocks into the
  :class:`~offroad.tiled.writer.LayerWriter` as they are computed, on the threaded
  scheduler whatever dask's default is (a ``Client`` made elsewhere becomes dask's
  default scheduler; ``client=None`` still means this machine's threads), one
  :func:`batch <batches>` of tiles after the other, so that memory holds a bounded number
  of tiles whatever the map's size. Progress: a bar of tiles written, on stderr.
- **distributed**: the workers compute the tiles (each reads its own windows of the
  DEM, so the workers must see ``dem_path``), the client writes each tile as it
  arrives, so the output file lives where the caller runs and no worker needs to
  write to it. At most :func:`in_flight` tiles are submitted at a time: finished tiles
  wait in the workers' memory only until this process has written them. Progress: a
  bar of tiles written, on stderr.
"""

from __future__ import annotations

import math
import sys
import threading
from collections.abc import Iterator
from typing import Any, cast

import dask
import dask.array as da
import distributed
import numpy as np
from dask.system import CPU_COUNT

from offroad.errors import InvalidInputError
from offroad.tiled.writer import LayerWriter

__all__ = [
    "TILES_PER_THREAD",
    "TileBar",
    "batches",
    "connect",
    "in_flight",
    "local_threads",
    "run_distributed",
    "run_threaded",
    "show_progress",
]

#: Tiles per thread of the local scheduler in a batch of the threaded build.
TILES_PER_THREAD = 8


def show_progress(progress: bool) -> bool:
    """A bar is drawn when asked for and stderr is a terminal (never into a log file)."""
    isatty = getattr(sys.stderr, "isatty", None)
    return bool(progress) and callable(isatty) and bool(isatty())


class TileBar:
    """``[#####.....]  45% 9/20 tiles`` on stderr, redrawn in place."""

    def __init__(self, total: int, width: int = 40) -> None:
        self.total, self.width, self.done = max(total, 1), width, 0
        self._draw()

    def _draw(self) -> None:
        frac = self.done / self.total
        filled = round(frac * self.width)
        bar = "#" * filled + "." * (self.width - filled)
        sys.stderr.write(f"\r[{bar}] {frac:4.0%} {self.done}/{self.total} tiles")
        sys.stderr.flush()

    def advance(self) -> None:
        self.done += 1
        self._draw()

    def close(self) -> None:
        sys.stderr.write("\n")
        sys.stderr.flush()


def local_threads() -> int:
    """The threads of dask's local threaded scheduler (``num_workers`` if configured)."""
    return max(1, int(dask.config.get("num_workers", None) or CPU_COUNT))


def _edges(axis: tuple[int, ...]) -> list[int]:
    return [int(e) for e in np.cumsum((0, *axis))]


def batches(
    chunks: tuple[tuple[int, ...], tuple[int, ...]], threads: int
) -> list[tuple[slice, slice]]:
    """The regions (in cells) of the threaded build's batches, row-major: rectangles of
    whole tiles that partition the map, each of about ``TILES_PER_THREAD * threads``
    tiles (a square of tiles, widened along a map too narrow for it).

    Why batches: on one graph of the whole map, dask's ordering sweeps the map in several
    passes that start at different rows, and at every seam between passes a whole row of
    DEM and ``f_r`` blocks waits in memory for the neighbours that still need its halo (a
    halo is a numpy slice, which keeps its whole block alive): the peak grew with the
    map's width times the number of seams (``tile_px=1024``, 2 threads, no file written:
    2.5 GB on 16384², 4.4 GB on 32768², 3.2 GB of it such blocks; 1.0 GB for both in
    batches). A batch's graph reads only its tiles and the ring of blocks around them, so
    memory holds at most one batch and its ring; the ring's blocks are read again by the
    next batches (about 2.25 reads per block with 4 × 4 tiles, cheap next to a tile's
    layers and its write). The layers are the same to the bit.

    >>> batches(((4, 4, 4), (4, 4, 4, 4, 3)), threads=1)  # 8 tiles: 3 x 3 (the last 3 x 2)
    [(slice(0, 12, None), slice(0, 12, None)), (slice(0, 12, None), slice(12, 19, None))]
    >>> [b[1] for b in batches(((5,), (5,) * 20), threads=1)]  # one row: 8 tiles wide
    [slice(0, 40, None), slice(40, 80, None), slice(80, 100, None)]
    """
    rows, cols = (_edges(axis) for axis in chunks)
    n_rows, n_cols = len(rows) - 1, len(cols) - 1
    target = TILES_PER_THREAD * max(1, int(threads))
    side = math.ceil(math.sqrt(target))
    step_r = min(side, n_rows)
    step_c = min(n_cols, math.ceil(target / step_r))
    step_r = min(n_rows, max(step_r, math.ceil(target / step_c)))
    return [
        (
            slice(rows[i], rows[min(i + step_r, n_rows)]),
            slice(cols[j], cols[min(j + step_c, n_cols)]),
        )
        for i in range(0, n_rows, step_r)
        for j in range(0, n_cols, step_c)
    ]


class _Counted:
    """The writer as a :func:`dask.array.store` target that advances a bar per block."""

    def __init__(self, writer: LayerWriter, bar: TileBar) -> None:
        self.writer, self.bar, self.lock = writer, bar, threading.Lock()

    def __setitem__(self, key: tuple[slice, slice], block: np.ndarray) -> None:
        self.writer[key] = block
        with self.lock:
            self.bar.advance()


def run_threaded(layers: da.Array, writer: LayerWriter, *, progress: bool) -> None:
    """Computes and writes every block with the local threaded scheduler, one
    :func:`batch <batches>` of tiles at a time."""
    bar = TileBar(int(np.prod(layers.numblocks))) if show_progress(progress) else None
    # dask's annotation names array-likes; its documented target is anything with
    # setitem, which the writer is (it locks on its own: lock=False here).
    target = cast(Any, writer if bar is None else _Counted(writer, bar))
    try:
        for region in batches(layers.chunks, local_threads()):
            da.store(layers[region], target, regions=region, lock=False, scheduler="threads")
    finally:
        if bar is not None:
            bar.close()


def _blocks(layers: da.Array) -> Iterator[tuple[tuple[slice, slice], object]]:
    """``(region, delayed block)`` of every block, row by row."""
    delayed = layers.to_delayed()
    r_edges, c_edges = (np.cumsum((0, *axis)) for axis in layers.chunks)
    for i in range(len(r_edges) - 1):
        for j in range(len(c_edges) - 1):
            region = (
                slice(int(r_edges[i]), int(r_edges[i + 1])),
                slice(int(c_edges[j]), int(c_edges[j + 1])),
            )
            yield region, delayed[i, j]


def in_flight(client: distributed.Client) -> int:
    """Tiles submitted at once: two per worker thread (one computing, one waiting)."""
    return max(2, 2 * sum(client.nthreads().values()))


def run_distributed(
    layers: da.Array, writer: LayerWriter, client: distributed.Client, *, progress: bool
) -> None:
    """Computes the blocks on ``client``'s workers and writes each here as it arrives."""
    jobs = _blocks(layers)
    where: dict[distributed.Future, tuple[slice, slice]] = {}
    done = distributed.as_completed(loop=client.loop)
    bar = TileBar(int(np.prod(layers.numblocks))) if show_progress(progress) else None

    def submit() -> None:
        job = next(jobs, None)
        if job is not None:
            region, block = job
            future = client.compute(block)
            where[future] = region
            done.add(future)

    try:
        for _ in range(in_flight(client)):
            submit()
        for future in done:
            region = where.pop(future)
            writer[region] = future.result()
            future.release()
            submit()
            if bar is not None:
                bar.advance()
    except BaseException:
        client.cancel(list(where))
        raise
    finally:
        if bar is not None:
            bar.close()


def connect(address: str, timeout_s: float = 10.0) -> distributed.Client:
    """A client of the dask scheduler at ``address`` (``tcp://host:8786``); the caller
    closes it.

    Raises:
        InvalidInputError: no scheduler answers there within ``timeout_s``.
    """
    try:
        return distributed.Client(address, timeout=timeout_s, set_as_default=False)
    except (OSError, ValueError, TypeError) as exc:
        raise InvalidInputError(
            f"cannot connect to the dask scheduler at {address}: {exc}"
        ) from None

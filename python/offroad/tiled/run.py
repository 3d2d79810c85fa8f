"""Running the tiled build: on dask's local threaded scheduler, or on a
:class:`dask.distributed.Client` (a ``LocalCluster`` or a real cluster).

- **threads** (``client=None``): :func:`dask.array.store` streams the blocks into the
  :class:`~offroad.tiled.writer.LayerWriter` as they are computed, on the threaded
  scheduler whatever dask's default is (a ``Client`` made elsewhere becomes dask's
  default scheduler; ``client=None`` still means this machine's threads). Progress:
  :class:`dask.diagnostics.ProgressBar` on stderr (tasks, not tiles).
- **distributed**: the workers compute the tiles (each reads its own windows of the
  DEM, so the workers must see ``dem_path``), the client writes each tile as it
  arrives, so the output file lives where the caller runs and no worker needs to
  write to it. At most :func:`in_flight` tiles are submitted at a time: finished tiles
  wait in the workers' memory only until this process has written them. Progress: a
  bar of tiles written, on stderr.
"""

from __future__ import annotations

import contextlib
import sys
from collections.abc import Iterator
from typing import Any, cast

import dask.array as da
import distributed
import numpy as np
from dask.diagnostics import ProgressBar

from offroad.errors import InvalidInputError
from offroad.tiled.writer import LayerWriter

__all__ = ["TileBar", "connect", "in_flight", "run_distributed", "run_threaded", "show_progress"]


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


def run_threaded(layers: da.Array, writer: LayerWriter, *, progress: bool) -> None:
    """Computes and writes every block with the local threaded scheduler."""
    bar: contextlib.AbstractContextManager[object] = (
        ProgressBar(out=sys.stderr) if show_progress(progress) else contextlib.nullcontext()
    )
    with bar:
        # dask's annotation names array-likes; its documented target is anything with
        # setitem, which the writer is (it locks on its own: lock=False here).
        da.store(layers, cast(Any, writer), lock=False, scheduler="threads")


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

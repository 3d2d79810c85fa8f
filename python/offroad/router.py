"""`Router`: exact repeated queries on one terrain with landmarks (ALT).

The graph `optimal` searches (its move set, risk weight, the vehicle's heading
limits and roll penalty, the `inflate_by_vehicle` mask) is fixed when the router
is built; then `landmarks` landmarks are chosen around the map's border on the
passable component (evenly spaced: for 8, the corners and the edge midpoints) and
their exact forward and backward distances over the directed moves are stored as
float32 (4 bytes per landmark and direction a cell: 64 bytes at 8). Every query is
`optimal`'s exact search with the landmark lower bound (from both ends on two
threads on large maps), so its `J` equals `offroad.plan(..., planner="optimal")`'s,
with far fewer expansions. See
docs/planners.md ("Router").

>>> import offroad
>>> sc = offroad.scenarios.paper(50)
>>> router = offroad.Router(sc.terrain, landmarks=4)
>>> a = router.plan(sc.start, sc.goal)
>>> b = offroad.plan(sc.terrain, sc.start, sc.goal, "optimal")
>>> abs(a.cost_j - b.cost_j) < 1e-9 * b.cost_j
True
>>> a.search_nodes < b.search_nodes
True
"""

from __future__ import annotations

import os
import sys
import time
from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np

from offroad import _core
from offroad._atomic import atomic_path
from offroad.config import Vehicle
from offroad.errors import InvalidInputError, InvalidParameterError
from offroad.planning import PlanOptions, PlanResult, _cell, _result, options_from, path_length_m
from offroad.smoothing import DEFAULT_SMOOTHER, SmootherName
from offroad.smoothing import smooth as smooth_path
from offroad.terrain import Terrain

__all__ = ["Router", "cached_router"]


def _threads(threads: int | None) -> int:
    if threads is None:
        return (
            len(os.sched_getaffinity(0))
            if hasattr(os, "sched_getaffinity")
            else os.cpu_count() or 1
        )
    if int(threads) < 1:
        raise InvalidParameterError(f"threads must be at least 1, got {threads!r}")
    return int(threads)


def _bar(done: int, total: int, elapsed_s: float) -> None:
    width = 30
    filled = width * done // max(total, 1)
    sys.stderr.write(
        f"\rlandmarks [{'#' * filled}{'.' * (width - filled)}] {done}/{total} {elapsed_s:.1f} s"
    )
    if done >= total:
        sys.stderr.write("\n")
    sys.stderr.flush()


class Router:
    """Landmark distances for exact `optimal` queries on one terrain.

    `Router(terrain, landmarks=8, threads=None, progress=False, *, vehicle=None,
    **options)`: `options` are `PlanOptions` fields fixing the graph
    (`risk_weight`, `optimal_neighbourhood`, `inflate_by_vehicle`; the others are
    query defaults). The two exact searches of each landmark (forward, backward)
    run on two threads when `threads` (default: the available parallelism) allows;
    `progress=True` prints a bar to stderr after each landmark. The router keeps
    copies of the layers it reads.
    """

    def __init__(
        self,
        terrain: Terrain,
        landmarks: int = 8,
        threads: int | None = None,
        progress: bool = False,
        *,
        vehicle: Vehicle | None = None,
        **options: Any,
    ) -> None:
        if int(landmarks) < 1:
            raise InvalidParameterError(f"landmarks must be at least 1, got {landmarks!r}")
        vehicle = Vehicle() if vehicle is None else vehicle
        opts = options_from("optimal", vehicle, options)
        n = _threads(threads)
        clock = time.perf_counter()
        core = _core.Router(terrain, opts, vehicle, int(landmarks))
        for i in range(int(landmarks)):
            added = core.add_landmark(min(n, 2))
            if progress:
                _bar(
                    int(landmarks) if added is None else i + 1,
                    int(landmarks),
                    time.perf_counter() - clock,
                )
            if added is None:
                break
        self._setup(core, terrain, opts, vehicle, time.perf_counter() - clock)

    def _setup(
        self,
        core: _core.Router,
        terrain: Terrain,
        opts: PlanOptions,
        vehicle: Vehicle,
        seconds: float,
    ) -> None:
        self._core = core
        self._terrain = terrain
        self._options = opts
        self._vehicle = vehicle
        self.preprocess_time_s = seconds

    @classmethod
    def load(
        cls,
        path: str | os.PathLike[str],
        terrain: Terrain,
        *,
        vehicle: Vehicle | None = None,
        **options: Any,
    ) -> Router:
        """The router saved at `path` by `save`, for `terrain` with the same options
        and vehicle; an `InvalidInputError` names what differs."""
        vehicle = Vehicle() if vehicle is None else vehicle
        opts = options_from("optimal", vehicle, options)
        clock = time.perf_counter()
        core = _core.Router.load(os.fspath(path), terrain, opts, vehicle)
        router = cls.__new__(cls)
        router._setup(core, terrain, opts, vehicle, time.perf_counter() - clock)
        return router

    def save(self, path: str | os.PathLike[str]) -> None:
        """Writes the landmarks atomically (the layout of docs/planners.md)."""
        with atomic_path(path) as tmp:
            self._core.save(os.fspath(tmp))

    @property
    def landmarks(self) -> list[tuple[int, int]]:
        """The landmark cells, in the order chosen."""
        return [(int(r), int(c)) for r, c in self._core.landmarks]

    def distances(self, i: int) -> tuple[np.ndarray, np.ndarray]:
        """Landmark `i`'s stored distances (float32, rounded up, `inf` where none):
        from it to every cell and from every cell to it, as two (rows, cols) arrays."""
        return self._core.distances(int(i))

    @property
    def bytes_per_cell(self) -> int:
        """Bytes of landmark distances per cell."""
        return int(self._core.bytes_per_cell)

    @property
    def options(self) -> PlanOptions:
        """The options the router was built with."""
        return self._options

    def _query_options(
        self, planner: str | None, options: dict[str, Any], base: PlanOptions | None = None
    ) -> PlanOptions:
        if planner is None:
            planner = base.planner if base is not None else "optimal"
        if planner not in ("optimal", "bounded"):
            raise InvalidParameterError(
                f"a Router answers planner='optimal' or 'bounded' queries, not {planner!r}"
            )
        return options_from(planner, self._vehicle, options, base=base or self._options)

    def _wrap(self, raw: Any, opts: PlanOptions) -> PlanResult:
        cells = raw["cells"]
        t = self._terrain
        result = _result(raw, opts, t.dem.cell_to_xy(cells), path_length_m(cells, t.cell_size_m))
        result.times_ms["search"] = result.search_time_ms
        return result

    def plan(
        self,
        start: tuple[int, int],
        goal: tuple[int, int],
        planner: str | None = None,
        *,
        options: PlanOptions | None = None,
        smooth: bool = False,
        smoother: SmootherName = DEFAULT_SMOOTHER,
        **overrides: Any,
    ) -> PlanResult:
        """The exact `optimal` route from `start` to `goal` ((row, col) cells), as
        `offroad.plan(terrain, start, goal, "optimal", options=..., smooth=...,
        **overrides)` gives it (`options`: a `PlanOptions` replacing the router's
        query defaults; its graph fields must be the router's). With
        `planner="bounded"`, the bounded search with the landmark bound: `J <= (1 +
        suboptimality)·J*`, proven by `lower_bound` / `gap_bound`."""
        opts = self._query_options(planner, overrides, options)
        result = self._wrap(self._core.plan(_cell("start", start), _cell("goal", goal), opts), opts)
        if smooth:
            sp = smooth_path(self._terrain, result, vehicle=self._vehicle, smoother=smoother)
            result.smoothed = sp
            result.key_cells = sp.key_cells
            result.times_ms["filter"] = sp.filter_time_ms
            result.times_ms["smooth"] = sp.smooth_time_ms
        return result

    def plan_many(
        self,
        pairs: Iterable[Sequence[tuple[int, int]]],
        threads: int | None = None,
        planner: str = "optimal",
        **options: Any,
    ) -> list[PlanResult]:
        """`plan` for each `(start, goal)` pair, on `threads` threads (default: the
        available parallelism), results in the order of `pairs`."""
        opts = self._query_options(planner, options)
        cells = [(_cell("start", s), _cell("goal", g)) for s, g in pairs]
        raws = self._core.plan_many(cells, opts, _threads(threads))
        return [self._wrap(raw, opts) for raw in raws]

    def update(self, obstacles: np.ndarray | None = None, **changes: Any) -> None:
        """Applies new obstacles (`obstacles`: a boolean mask, True = now
        impassable) without redoing the landmarks: costs only increase, so the
        landmark bounds stay admissible and the queries exact. Anything that could
        lower a cost (removing an obstacle, another layer) is refused: build a new
        Router for it."""
        if changes:
            raise InvalidParameterError(
                f"Router.update takes only new obstacles, not {', '.join(sorted(changes))}: "
                "a change that may lower a cost breaks the landmark bounds; build a new Router"
            )
        if obstacles is None:
            return
        self._core.block(np.ascontiguousarray(obstacles, dtype=bool))


def cached_router(
    path: str | os.PathLike[str],
    terrain: Terrain,
    *,
    vehicle: Vehicle | None = None,
    landmarks: int = 8,
    **options: Any,
) -> tuple[Router, str]:
    """The router cached at `path` for `terrain`, `vehicle` and `options`: loaded
    when the file matches them, else built and saved there (atomically). Returns
    the router and a line saying which (for the command line's stderr)."""
    if os.path.exists(path):
        try:
            router = Router.load(path, terrain, vehicle=vehicle, **options)
        except InvalidInputError as e:
            reason = f"router cache {os.fspath(path)} does not match ({e}): rebuilt"
        else:
            return router, (
                f"router cache {os.fspath(path)}: loaded ({len(router.landmarks)} landmarks, "
                f"{router.preprocess_time_s:.2f} s)"
            )
    else:
        reason = f"router cache {os.fspath(path)}: built"
    router = Router(terrain, landmarks=landmarks, vehicle=vehicle, **options)
    router.save(path)
    return router, (
        f"{reason} and saved ({len(router.landmarks)} landmarks, {router.preprocess_time_s:.2f} s)"
    )

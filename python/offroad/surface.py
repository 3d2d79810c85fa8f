"""Accumulated-cost surfaces and corridors: what GRASS `r.cost` and Whitebox
`CostDistance` give, on offroad's terrain model.

- `cost_surface(terrain, sources, ...)`: the least cost J from the nearest source
  to every cell, on exactly the graph `plan(..., planner="optimal")` searches
  (its moves, costs, crossed-cell rule, heading limits, `inflate_by_vehicle`), so
  `surface.cost[goal]` is that plan's J; with the direction of the next step
  toward the source (a backlink raster) and the allocation (which source);
- `corridor(terrain, a, b, tolerance)`: the cells on some path from `a` to `b`
  costing at most `(1 + tolerance)·J*`;
- `cost_surface_on_costmap(cost, sources, ...)`: the same on your own cost raster
  (`plan_on_costmap`'s model; with `corner_cutting=True` Whitebox's and
  scikit-image `MCP_Geometric`'s).

Direction codes index `CostSurface.steps`: code `k` means the next cell toward
the source is `(row + steps[k][0], col + steps[k][1])`; 255 (`NO_DIRECTION`) at
the sources and the cells not settled. With the 8 moves (`STEPS_8`) the codes
run clockwise from north: 0 N, 1 NE, 2 E, 3 SE, 4 S, 5 SW, 6 W, 7 NW; the 24
moves (`STEPS_24`) add the 16 cells of the 5×5 ring from (-2, 0) clockwise.

>>> import offroad
>>> sc = offroad.scenarios.paper(50)
>>> s = offroad.cost_surface(sc.terrain, sc.start)
>>> r = offroad.plan(sc.terrain, sc.start, sc.goal, "optimal")
>>> bool(abs(s.cost[sc.goal] - r.cost_j) < 1e-9 * r.cost_j)
True
>>> abs(s.path_to(sc.goal).cost_j - r.cost_j) < 1e-9 * r.cost_j
True
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from offroad import _core
from offroad.config import Vehicle
from offroad.errors import InvalidInputError, InvalidParameterError, NoPathError
from offroad.planning import PlanOptions, PlanResult, _cell_size_pair, options_from, path_length_m

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

    from offroad.terrain import Terrain

__all__ = [
    "NO_DIRECTION",
    "NO_SOURCE",
    "STEPS_8",
    "STEPS_24",
    "CostSurface",
    "corridor",
    "cost_surface",
    "cost_surface_on_costmap",
]

#: The direction code of a source, or of a cell the search did not settle.
NO_DIRECTION = 255
#: The allocation of a cell the search did not settle.
NO_SOURCE = -1
#: The steps of the direction codes 0-23 (`optimal_neighbourhood=24`): the 8
#: neighbours clockwise from north, then the 5×5 ring clockwise from (-2, 0) (the
#: core's move order).
STEPS_24: tuple[tuple[int, int], ...] = tuple((int(a), int(b)) for a, b in _core.STEPS_24)
#: The steps of the direction codes 0-7 (8 moves, clockwise from north).
STEPS_8: tuple[tuple[int, int], ...] = STEPS_24[:8]


@dataclass(frozen=True)
class CostSurface:
    """An accumulated-cost surface (see the module notes).

    `cost` float64 (inf where unreachable, over `max_cost`, or not settled before
    every target was), `direction` uint8 codes into `steps` (the step toward the
    source; `NO_DIRECTION` = none), `source_index` int32 (which of `sources` each
    cell is cheapest from; `NO_SOURCE` = none; None when not computed), `sources`
    the (row, col) cells in the order given. `backward=True` surfaces hold the
    cost of driving from each cell to its source. `settled` counts the cells the
    flood closed, `time_ms` its wall time.
    """

    cost: np.ndarray
    direction: np.ndarray
    source_index: np.ndarray | None
    sources: tuple[tuple[int, int], ...]
    steps: tuple[tuple[int, int], ...]
    backward: bool
    settled: int
    time_ms: float
    cell_size_m: tuple[float, float]
    options: PlanOptions | None = None
    _terrain: Terrain | None = field(default=None, repr=False, compare=False)
    _costmap: np.ndarray | None = field(default=None, repr=False, compare=False)
    _vehicle: Vehicle | None = field(default=None, repr=False, compare=False)

    @property
    def shape(self) -> tuple[int, int]:
        """(rows, cols) of the rasters."""
        return (int(self.cost.shape[0]), int(self.cost.shape[1]))

    def trace(self, cell: tuple[int, int]) -> np.ndarray:
        """The cells from `cell` along the directions to its source (n×2, `cell`
        first, the source last).

        Raises `InvalidInputError` for a cell outside the map or not settled.
        """
        r, c = _one_cell("cell", cell)
        rows, cols = self.shape
        if not (0 <= r < rows and 0 <= c < cols):
            raise InvalidInputError(
                f"cell {(r, c)} is outside the map of {rows} rows x {cols} columns"
            )
        if not np.isfinite(self.cost[r, c]):
            raise InvalidInputError(
                f"cell {(r, c)} was not reached from the sources (unreachable, over max_cost, "
                "or the search stopped at its targets first)"
            )
        out = [(r, c)]
        code = int(self.direction[r, c])
        # A chain never revisits a cell: each step strictly lowers the cost, or
        # keeps it on zero-cost moves whose parents still form a tree.
        while code != NO_DIRECTION and len(out) <= rows * cols:
            dr, dc = self.steps[code]
            r, c = r + dr, c + dc
            out.append((r, c))
            code = int(self.direction[r, c])
        return np.asarray(out, dtype=np.int64)

    def path_to(self, cell: tuple[int, int]) -> PlanResult:
        """The least-cost path between `cell` and its cheapest source, as a
        `PlanResult` (from the source to `cell`; for a `backward` surface from
        `cell` to the source). Its `cost_j` is re-summed along the path by the
        path evaluation (`offroad.evaluate_cells`, or the cost raster's model),
        independently of the flood; `search_cost` is `cost[cell]`.
        """
        r, c = _one_cell("cell", cell)
        cells = self.trace((r, c))
        if not self.backward:
            cells = cells[::-1].copy()
        length = path_length_m(cells, self.cell_size_m)
        if self._terrain is not None:
            opts = self.options if self.options is not None else PlanOptions(planner="optimal")
            m = _core.evaluate_cells(
                self._terrain, cells, self._vehicle or Vehicle(), float(opts.risk_weight)
            )
            cost_j, terrain_cost, risk = (
                float(m["cost_j"]),
                float(m["terrain_cost"]),
                float(m["risk"]),
            )
            xy = self._terrain.dem.cell_to_xy(cells)
            planner = "optimal"
        else:
            assert self._costmap is not None
            cost_j = _costmap_path_cost(self._costmap, cells, self.cell_size_m)
            terrain_cost, risk = cost_j, 0.0
            dx, dy = self.cell_size_m
            xy = np.column_stack([(cells[:, 1] + 0.5) * dx, -(cells[:, 0] + 0.5) * dy])
            opts, planner = None, "costmap"
        searched = float(self.cost[r, c])
        bound = min(searched, cost_j)
        return PlanResult(
            planner=planner,
            cells=cells,
            xy=np.asarray(xy, dtype=np.float64),
            length_m=length,
            search_nodes=self.settled,
            forward_nodes=0 if self.backward else self.settled,
            backward_nodes=self.settled if self.backward else 0,
            pushes=0,
            reopenings=0,
            search_time_ms=self.time_ms,
            cost_j=cost_j,
            terrain_cost=terrain_cost,
            risk=risk,
            search_cost=searched,
            meeting_cell=None,
            closed_by=None,
            lower_bound=bound,
            gap_bound=(cost_j / bound - 1.0) if bound > 0 else None,
            options=opts,
        )


def _costmap_path_cost(
    cost: np.ndarray, cells: np.ndarray, cell_size_m: tuple[float, float]
) -> float:
    """Σ d·(c_a + c_b)/2 over the moves of `cells` (the cost raster's model)."""
    if len(cells) < 2:
        return 0.0
    dx, dy = cell_size_m
    d = np.diff(cells.astype(np.float64), axis=0)
    length = np.hypot(d[:, 1] * dx, d[:, 0] * dy)
    c = cost[cells[:, 0], cells[:, 1]]
    return float((length * (c[:-1] + c[1:]) / 2.0).sum())


def _surface(
    raw: dict[str, Any],
    sources: list[tuple[int, int]],
    backward: bool,
    cell_size_m: tuple[float, float],
    **extra: Any,
) -> CostSurface:
    """The `CostSurface` of the binding's dict."""
    return CostSurface(
        cost=raw["cost"],
        direction=raw["direction"],
        source_index=raw["source_index"],
        sources=tuple(sources),
        steps=tuple((int(p), int(q)) for p, q in raw["steps"]),
        backward=bool(backward),
        settled=int(raw["settled"]),
        time_ms=float(raw["time_ms"]),
        cell_size_m=cell_size_m,
        **extra,
    )


def _one_cell(name: str, value: Any) -> tuple[int, int]:
    try:
        r, c = value
        if isinstance(r, bool | np.bool_) or isinstance(c, bool | np.bool_):
            raise ValueError
        if not (float(r).is_integer() and float(c).is_integer()):
            raise ValueError
        return int(r), int(c)
    except (TypeError, ValueError):
        raise InvalidInputError(
            f"{name} must be a (row, col) pair of integers, got {value!r}"
        ) from None


def _cells(
    name: str, value: Any, shape: tuple[int, int], *, allow_empty: bool = False
) -> list[tuple[int, int]]:
    """Cells from one (row, col) pair, a sequence of them, an n×2 integer array,
    or a boolean mask of the raster's shape (its True cells, row-major)."""
    if value is None:
        if allow_empty:
            return []
        raise InvalidInputError(f"{name} must be given")
    a = np.asarray(value)
    if a.dtype == np.bool_:
        if a.shape != shape:
            raise InvalidInputError(
                f"a boolean {name} mask must have the raster's shape {shape}, got {a.shape}"
            )
        return [(int(r), int(c)) for r, c in np.argwhere(a)]
    if a.ndim == 1 and a.shape[0] == 2:
        return [_one_cell(name, value)]
    if isinstance(value, Sequence | np.ndarray):
        out = [_one_cell(f"{name}[{k}]", v) for k, v in enumerate(value)]
        if out or allow_empty:
            return out
    raise InvalidInputError(
        f"{name} must be a (row, col) pair, a list of them or a boolean mask, got {value!r}"
    )


def _budget(max_cost: float | None) -> float | None:
    if max_cost is None:
        return None
    try:
        m = float(max_cost)
    except (TypeError, ValueError):
        m = float("nan")
    if not m >= 0.0:
        raise InvalidParameterError(f"max_cost must be a number >= 0, got {max_cost!r}")
    return m


def cost_surface(
    terrain: Terrain,
    sources: Any,
    targets: Any = None,
    max_cost: float | None = None,
    *,
    backward: bool = False,
    allocation: bool = True,
    source_costs: Sequence[float] | None = None,
    vehicle: Vehicle | None = None,
    options: PlanOptions | None = None,
    **overrides: Any,
) -> CostSurface:
    """The accumulated-cost surface from `sources` on `terrain` (see the module
    notes): exact on `optimal`'s graph for `options` / `overrides` (PlanOptions
    fields: `risk_weight`, `optimal_neighbourhood`, `inflate_by_vehicle`, limits)
    and `vehicle` (heading limits, footprint).

    `sources` and `targets`: a (row, col) cell, a list of them, or a boolean mask.
    With `targets` the flood stops once every target is settled (cells settled
    later stay inf); with `max_cost` no cell costing more is settled.
    `backward=True` gives the cost of driving from each cell to its source.
    `allocation=False` skips `source_index` (4 bytes a cell). `source_costs` gives
    each source an initial cost (finite, >= 0; default 0): the flood continues
    from known costs, as the tiles of `offroad.tiled.plan` do.
    """
    vehicle = Vehicle() if vehicle is None else vehicle
    opts = options_from("optimal", vehicle, overrides, base=options)
    shape = (int(terrain.shape[0]), int(terrain.shape[1]))
    src = _cells("sources", sources, shape)
    tgt = _cells("targets", targets, shape, allow_empty=True)
    costs = None if source_costs is None else [float(g) for g in source_costs]
    raw = _core.cost_surface(
        terrain, src, tgt, _budget(max_cost), bool(backward), bool(allocation), opts, vehicle, costs
    )
    cell = (float(terrain.cell_size_m[0]), float(terrain.cell_size_m[1]))
    return _surface(raw, src, backward, cell, options=opts, _terrain=terrain, _vehicle=vehicle)


def corridor(
    terrain: Terrain,
    a: tuple[int, int],
    b: tuple[int, int],
    tolerance: float = 0.05,
    *,
    vehicle: Vehicle | None = None,
    options: PlanOptions | None = None,
    **overrides: Any,
) -> np.ndarray:
    """The boolean raster of the cells lying on some path from `a` to `b` whose J
    is at most `(1 + tolerance)·J*` (J* the optimum): the cells where the cost
    from `a` plus the cost to `b` is within that budget (two floods, each stopped
    at the budget). `a` itself is in it whenever `b` is reachable.
    """
    try:
        tol = float(tolerance)
    except (TypeError, ValueError):
        tol = float("nan")
    if not (tol >= 0.0 and np.isfinite(tol)):
        raise InvalidParameterError(f"tolerance must be a finite number >= 0, got {tolerance!r}")
    a, b = _one_cell("a", a), _one_cell("b", b)
    kw: dict[str, Any] = dict(vehicle=vehicle, options=options, allocation=False, **overrides)
    to_b = cost_surface(terrain, a, targets=b, **kw)
    j_star = float(to_b.cost[b])
    if not np.isfinite(j_star):
        raise NoPathError(f"no path from {a} to {b}: the corridor is empty")
    # A relative margin for rounding: the two floods sum in another order.
    budget = (1.0 + tol) * j_star * (1.0 + 1e-12) + 1e-12
    fwd = cost_surface(terrain, a, max_cost=budget, **kw)
    bwd = cost_surface(terrain, b, max_cost=budget, backward=True, **kw)
    with np.errstate(invalid="ignore"):
        return np.asarray((fwd.cost + bwd.cost) <= budget)


def cost_surface_on_costmap(
    cost: ArrayLike,
    sources: Any,
    cell_size_m: float | tuple[float, float] = 1.0,
    corner_cutting: bool = False,
    *,
    targets: Any = None,
    max_cost: float | None = None,
    backward: bool = False,
    allocation: bool = True,
) -> CostSurface:
    """The accumulated-cost surface on your own cost raster (cost per metre of
    each cell; NaN or inf blocks it; negative is an error): the move a → b of d
    metres costs d·(c_a + c_b)/2 (`plan_on_costmap`'s model), 8 moves, a diagonal
    needing both orthogonal cells open unless `corner_cutting` (then it equals
    Whitebox `cost_distance` and scikit-image `MCP_Geometric.find_costs`).
    `cell_size_m` is a number or (dx, dy). Other arguments as `cost_surface`.

    >>> s = cost_surface_on_costmap(np.ones((3, 3)), (0, 0), corner_cutting=True)
    >>> round(float(s.cost[2, 2]), 6), STEPS_8[s.direction[2, 2]]
    (2.828427, (-1, -1))
    """
    a = np.asarray(cost)
    if a.ndim != 2 or a.shape[0] == 0 or a.shape[1] == 0:
        raise InvalidInputError(f"cost must be a non-empty 2-D array, got shape {a.shape}")
    if not np.issubdtype(a.dtype, np.number) or np.iscomplexobj(a):
        raise InvalidInputError(f"cost must be a real numeric array, got dtype {a.dtype}")
    a = np.ascontiguousarray(a, dtype=np.float64)
    dx, dy = _cell_size_pair(cell_size_m)
    shape = (int(a.shape[0]), int(a.shape[1]))
    src = _cells("sources", sources, shape)
    tgt = _cells("targets", targets, shape, allow_empty=True)
    raw = _core.cost_surface_on_costmap(
        a,
        src,
        tgt,
        _budget(max_cost),
        bool(backward),
        bool(allocation),
        bool(corner_cutting),
        (dx, dy),
    )
    return _surface(raw, src, backward, (dx, dy), _costmap=a)

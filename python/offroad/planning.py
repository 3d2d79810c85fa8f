"""Planning: `plan` on a Terrain with any planner, `plan_on_costmap` on your own
cost raster. Both return a `PlanResult`, which always holds a path; every reason
for not having one is an `offroad.PlanningError` subclass.

>>> import offroad
>>> sc = offroad.scenarios.paper(50)
>>> r = offroad.plan(sc.terrain, sc.start, sc.goal, planner="optimal")
>>> tuple(r.cells[0]) == sc.start and tuple(r.cells[-1]) == sc.goal
True
"""

from __future__ import annotations

import dataclasses
import warnings
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Literal, get_args

import numpy as np

from offroad import _core
from offroad.blocked import blocked_reason as _blocked_reason
from offroad.blocked import nearest_blocked as _nearest_blocked
from offroad.blocked import why_impassable as why_impassable  # re-exported
from offroad.config import Vehicle
from offroad.errors import (
    GoalBlockedError,
    InvalidInputError,
    InvalidParameterError,
    StartBlockedError,
    UnknownNameError,
)
from offroad.smoothing import DEFAULT_SMOOTHER, SmoothedPath, SmootherName, SmoothParams
from offroad.smoothing import smooth as smooth_path

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

    from offroad.terrain import Terrain

#: A planner name (for type checkers).
PlannerName = Literal["astar-2d", "astar-3d", "ta-astar", "ta-bvns", "optimal", "bounded"]

#: The planner of `plan` and `offroad plan` when none is named: the bounded
#: search, a route proven within `suboptimality` (5 %) of the optimum. The
#: paper's planners stay available by name (`offroad paper` runs them).
DEFAULT_PLANNER: PlannerName = "bounded"
#: Every planner name: the paper's five, then `bounded`.
PLANNERS: tuple[PlannerName, ...] = get_args(PlannerName)
#: The planners of the paper's tables (and `optimal`), in their order: the
#: ones `offroad paper` reproduces.
PAPER_PLANNERS: tuple[PlannerName, ...] = PLANNERS[:5]


@dataclass(frozen=True)
class PlanOptions:
    """Options of the planners (field names as the Rust `PlanOptions`).

    `alpha`, `beta`, `gamma` weigh g, the heuristic and the potential in the
    priority of Eq. (9); `w` is the cost per obstacle cell near a segment
    (Eq. 12); `g_balance` is G of Eq. (9) (None = 1 / max map side in metres);
    `bidirectional`, `variable_neighbourhood`, `exponential_weighting` switch the
    three mechanisms of TA-BVNS-A* (D7, D9, D10); `risk_weight` adds
    `risk_weight · Σ P·d` to the objective J; `max_expansions` and `max_time_ms`
    bound the search (hitting one raises `PlannerTimeoutError`).
    `optimal_neighbourhood` is 24 (every move any planner can make, so no planner
    beats it on J) or 8. `parallel` (on by default) lets `optimal`, `bounded` and
    `plan_on_costmap` search from both ends on two threads on rasters of at least
    2^18 cells (1.6-2.6x faster on 2 cores), in lockstep phases, so the results
    are the same every run; `parallel=False` gives the one-thread search (other
    node counts and, on exact ties, possibly another optimal path).
    `inflate_by_vehicle=True` makes every planner treat as impassable each cell
    whose centre lies closer than the vehicle's footprint clearance
    (`Vehicle.required_clearance_m`) to an impassable cell's edge
    (`inflated_mask`), so the route keeps the clearance the smoother checks
    (docs/planners.md); off by default and in the paper scenarios.
    `suboptimality` is the ε of `planner="bounded"`: its route costs at most
    (1 + ε) times the optimum, proven (`PlanResult.gap_bound` <= ε).
    """

    planner: PlannerName = DEFAULT_PLANNER
    alpha: float = 0.1
    beta: float = 0.75
    gamma: float = 0.15
    w: float = 1.5
    g_balance: float | None = None
    safety_distance_m: float = 1.0
    bidirectional: bool = True
    variable_neighbourhood: bool = True
    exponential_weighting: bool = True
    risk_weight: float = 0.0
    max_expansions: int | None = None
    max_time_ms: float | None = None
    record_closed: bool = True
    optimal_neighbourhood: int = 24
    parallel: bool = True
    inflate_by_vehicle: bool = False
    suboptimality: float = 0.05

    def __post_init__(self) -> None:
        if self.planner not in PLANNERS:
            # The core raises the same error; checking here names it before any work.
            raise UnknownNameError(
                f"unknown planner '{self.planner}'; choose one of: {', '.join(PLANNERS)}"
            )
        _core.validate_plan_options(self)


@dataclass
class PlanResult:
    """A found path and how the search got there.

    `cells` is n×2 (row, col), start first; `xy` the cell centres in the DEM's
    CRS (metres from the raster's top-left corner, y up, for `plan_on_costmap`);
    `length_m` the path's 2D length in metres on every DEM, geographic ones
    included (it is measured with the cells' metre size, not from `xy`).
    `cost_j` is the objective J (Σ D4 step cost + risk_weight·Σ P·d),
    `terrain_cost` Σ D4, `search_nodes` the cells closed by all searches
    (`forward_nodes` + `backward_nodes`). `closed` is the boolean mask of closed
    cells (`closed_by`: 1 forward, 2 backward, 3 both). `search_cost` is the cost
    the planner's own search accumulated (Euclidean metres for astar-2d, the 3D
    cost for astar-3d, D4 for the TA planners). `lower_bound` is a proven
    lower bound on the optimum J* (J itself for `optimal` and
    `plan_on_costmap`, the least open g + h for `bounded`, the admissible
    h(start) for the paper planners; 0 when start == goal) and `gap_bound`
    = cost_j / lower_bound - 1 the gap it proves (None for a zero bound).
    """

    planner: str
    cells: np.ndarray
    xy: np.ndarray
    length_m: float
    search_nodes: int
    forward_nodes: int
    backward_nodes: int
    pushes: int
    reopenings: int
    search_time_ms: float
    cost_j: float
    terrain_cost: float
    risk: float
    search_cost: float
    meeting_cell: tuple[int, int] | None
    closed_by: np.ndarray | None
    lower_bound: float | None = None
    gap_bound: float | None = None
    options: PlanOptions | None = None
    key_cells: np.ndarray | None = None
    smoothed: SmoothedPath | None = None
    times_ms: dict[str, float] = field(default_factory=dict)

    @property
    def cost_J(self) -> float:
        """Deprecated alias of `cost_j` (removed in the next release)."""
        warnings.warn("cost_J is deprecated; use cost_j", DeprecationWarning, stacklevel=2)
        return self.cost_j

    @property
    def closed(self) -> np.ndarray | None:
        """Boolean mask of the cells closed by any search."""
        return None if self.closed_by is None else self.closed_by > 0

    def __repr__(self) -> str:
        return (
            f"PlanResult({self.planner}: {len(self.cells)} cells, {self.length_m:.2f} m, "
            f"J={self.cost_j:.2f}, {self.search_nodes} search nodes, {self.search_time_ms:.3f} ms)"
        )


def path_length_m(cells: np.ndarray, cell_size_m: tuple[float, float]) -> float:
    """2D length in metres of the polyline through the centres of `cells` (n×2 row, col)
    on cells of `cell_size_m = (dx, dy)` metres.

    >>> path_length_m(np.array([[0, 0], [1, 1], [1, 2]]), (3.0, 4.0))
    8.0
    """
    dx, dy = cell_size_m
    d = np.diff(np.asarray(cells, dtype=np.float64), axis=0)
    return float(np.hypot(d[:, 1] * dx, d[:, 0] * dy).sum())


def _cell(name: str, value: Any) -> tuple[int, int]:
    try:
        r, c = value
        if isinstance(r, float | np.floating) or isinstance(c, float | np.floating):
            if not (float(r).is_integer() and float(c).is_integer()):
                raise ValueError
        return int(r), int(c)
    except (TypeError, ValueError):
        raise InvalidInputError(
            f"{name} must be a (row, col) pair of integers, got {value!r}"
        ) from None


def options_from(
    planner: str | None,
    vehicle: Vehicle | None,
    options: dict[str, Any],
    base: PlanOptions | None = None,
) -> PlanOptions:
    """The PlanOptions of a call: `base` (or the defaults) with `options` (keyword
    overrides, `PlanOptions` field names) and `planner` replaced. Unknown names are
    a clear error. Without an explicit `safety_distance_m` (in `options` or a given
    `base`) the vehicle's half width is the D8 safety distance.
    """
    names = {f.name for f in dataclasses.fields(PlanOptions)}
    unknown = sorted(set(options) - names)
    if unknown:
        raise InvalidParameterError(
            f"unknown plan option(s) {', '.join(unknown)}; known: {', '.join(sorted(names - {'planner'}))}"
        )
    if base is not None and not isinstance(base, PlanOptions):
        raise InvalidParameterError(
            f"options must be an offroad.PlanOptions, got {type(base).__name__}"
        )
    changes = dict(options)
    if planner is not None:
        changes["planner"] = planner
    if vehicle is not None and base is None and "safety_distance_m" not in changes:
        changes["safety_distance_m"] = vehicle.width_m / 2.0
    return dataclasses.replace(base if base is not None else PlanOptions(), **changes)


def smooth_params_for(sample_spacing_m: float | None) -> SmoothParams:
    """The `SmoothParams` of `plan(..., sample_spacing_m=...)`: the defaults with that
    spacing (None = automatic, `offroad.smoothing.auto_sample_spacing_m`); a bad value
    is an `InvalidParameterError` before any search."""
    if sample_spacing_m is None:
        return SmoothParams()
    if isinstance(sample_spacing_m, bool) or not isinstance(sample_spacing_m, int | float):
        raise InvalidParameterError(
            f"sample_spacing_m must be a number of metres > 0 or None, got {sample_spacing_m!r}"
        )
    return SmoothParams(sample_spacing_m=float(sample_spacing_m))


def attach_smoothed(
    terrain: Terrain,
    result: PlanResult,
    vehicle: Vehicle,
    smoother: SmootherName,
    params: SmoothParams,
) -> PlanResult:
    """Smooths `result` in place (`smoothed`, `key_cells`, the filter and smooth times)
    and returns it."""
    sp = smooth_path(terrain, result, vehicle=vehicle, smoother=smoother, smooth_params=params)
    result.smoothed = sp
    result.key_cells = sp.key_cells
    result.times_ms["filter"] = sp.filter_time_ms
    result.times_ms["smooth"] = sp.smooth_time_ms
    return result


def plan(
    terrain: Terrain,
    start: tuple[int, int],
    goal: tuple[int, int],
    planner: PlannerName | None = None,
    *,
    options: PlanOptions | None = None,
    vehicle: Vehicle | None = None,
    smooth: bool = False,
    smoother: SmootherName = DEFAULT_SMOOTHER,
    sample_spacing_m: float | None = None,
    **overrides: Any,
) -> PlanResult:
    """Plans a path from `start` to `goal` ((row, col) cells) on `terrain`.

    `planner` is one of `PLANNERS` (default: `options.planner`, else
    `DEFAULT_PLANNER`, "bounded": proven within 5 % of the optimum);
    `options` a `PlanOptions`, and `overrides` replace its fields by name
    (`plan(t, a, b, "optimal", max_time_ms=50)`). With `smooth=True` the result
    also holds the filtered key cells and the smoothed path (`result.smoothed`,
    see `offroad.smooth`, sampled at most `sample_spacing_m` apart: None = automatic,
    a quarter of the smaller cell side), and `times_ms` the time of each stage.

    A start or goal on an impassable cell raises `StartBlockedError` /
    `GoalBlockedError` saying why (`why_impassable`: nodata, water, an obstacle, too
    steep, or within the vehicle's footprint of one with `inflate_by_vehicle`).
    """
    vehicle = Vehicle() if vehicle is None else vehicle
    opts = options_from(planner, vehicle, overrides, base=options)
    params = smooth_params_for(sample_spacing_m) if smooth else None
    t = terrain
    a, b = _cell("start", start), _cell("goal", goal)
    try:
        raw = _core.plan(t, a, b, opts, vehicle)
    except (StartBlockedError, GoalBlockedError) as e:
        r, c = a if isinstance(e, StartBlockedError) else b
        if bool(t.impassable[r, c]):
            extra = f": {_blocked_reason(t, r, c)}"
        else:  # inside the footprint of an impassable cell (inflate_by_vehicle)
            near = _nearest_blocked(t, r, c, vehicle.required_clearance_m)
            if near is None:
                raise
            (br, bc), _ = near
            extra = f"; the nearest impassable cell is ({br}, {bc}): {_blocked_reason(t, br, bc)}"
        raise type(e)(f"{e}{extra}") from None
    cells = raw["cells"]
    result = _result(raw, opts, t.dem.cell_to_xy(cells), path_length_m(cells, t.cell_size_m))
    result.times_ms["search"] = result.search_time_ms
    result.times_ms["layers"] = t.build_time_ms
    if params is not None:
        attach_smoothed(t, result, vehicle, smoother, params)
    return result


def inflated_mask(terrain: Terrain, vehicle: Vehicle | None = None) -> np.ndarray:
    """The impassable mask every planner searches with `inflate_by_vehicle=True`:
    the terrain's impassable cells and each cell whose centre lies closer than
    `vehicle.required_clearance_m` (width_m / 2 + safety_distance_m) to an
    impassable cell's square, in metres (non-square cells included).

    >>> import offroad
    >>> sc = offroad.scenarios.paper(50)
    >>> m = inflated_mask(sc.terrain, offroad.Vehicle(width_m=1.0))
    >>> bool((m >= sc.terrain.impassable).all())
    True
    """
    vehicle = Vehicle() if vehicle is None else vehicle
    return _core.inflated_mask(terrain, vehicle)


def _result(
    raw: Mapping[str, Any], opts: PlanOptions, xy: np.ndarray, length_m: float
) -> PlanResult:
    mc = raw["meeting_cell"]
    return PlanResult(
        planner=opts.planner,
        cells=raw["cells"],
        xy=xy,
        length_m=length_m,
        search_nodes=raw["search_nodes"],
        forward_nodes=raw["forward_nodes"],
        backward_nodes=raw["backward_nodes"],
        pushes=raw["pushes"],
        reopenings=raw["reopenings"],
        search_time_ms=raw["search_time_ms"],
        cost_j=raw["cost_j"],
        terrain_cost=raw["terrain_cost"],
        risk=raw["risk"],
        search_cost=raw["search_cost"],
        meeting_cell=None if mc is None else (int(mc[0]), int(mc[1])),
        closed_by=raw["closed_by"],
        lower_bound=raw["lower_bound"],
        gap_bound=raw["gap_bound"],
        options=opts,
    )


def _cell_size_pair(value: float | tuple[float, float]) -> tuple[float, float]:
    try:
        pair = (float(value), float(value)) if np.ndim(value) == 0 else tuple(map(float, value))  # type: ignore[arg-type]
    except (TypeError, ValueError):
        pair = ()
    if len(pair) != 2 or not all(np.isfinite(v) and v > 0 for v in pair):
        raise InvalidParameterError(
            f"cell_size_m must be a finite number > 0 or a (dx, dy) pair of them, got {value!r}"
        )
    return pair[0], pair[1]


def plan_on_costmap(
    cost: ArrayLike,
    start: tuple[int, int],
    goal: tuple[int, int],
    corner_cutting: bool = False,
    *,
    cell_size_m: float | tuple[float, float] = 1.0,
    max_expansions: int | None = None,
    max_time_ms: float | None = None,
    record_closed: bool = True,
    parallel: bool = True,
) -> PlanResult:
    """Exact least-cost path on your own cost raster (cost per metre of each cell).

    Edge cost `d · (c_a + c_b) / 2` with d the move's length in metres
    (`cell_size_m`, a number or `(dx, dy)`, as scikit-image's `sampling`; 1 m
    cells by default, so d = 1 or √2: `MCP_Geometric`'s model); NaN or inf blocks
    a cell; a negative cost is an error. Without `corner_cutting` a diagonal move
    needs both orthogonal cells open. `cost_j` is the path's total cost,
    `length_m` its length in metres; `xy` is the cell centres in metres from the
    raster's top-left corner, y up: `((col + 0.5)·dx, -(row + 0.5)·dy)`.
    `parallel` (on by default) searches large rasters from both ends on two
    threads (see `PlanOptions`).

    >>> r = plan_on_costmap(np.ones((5, 5)), (0, 0), (4, 4), cell_size_m=2.0)
    >>> round(r.length_m, 4), round(r.cost_j, 4)
    (11.3137, 11.3137)
    """
    a = np.asarray(cost)
    if a.ndim != 2 or a.shape[0] == 0 or a.shape[1] == 0:
        raise InvalidInputError(f"cost must be a non-empty 2-D array, got shape {a.shape}")
    if not np.issubdtype(a.dtype, np.number) or np.iscomplexobj(a):
        raise InvalidInputError(f"cost must be a real numeric array, got dtype {a.dtype}")
    a = np.ascontiguousarray(a, dtype=np.float64)
    dx, dy = _cell_size_pair(cell_size_m)
    opts = PlanOptions(
        planner="optimal",
        max_expansions=max_expansions,
        max_time_ms=max_time_ms,
        record_closed=record_closed,
        parallel=bool(parallel),
    )
    raw = _core.plan_on_costmap(
        a, _cell("start", start), _cell("goal", goal), bool(corner_cutting), opts, (dx, dy)
    )
    cells = raw["cells"]
    xy = np.column_stack([(cells[:, 1] + 0.5) * dx, -(cells[:, 0] + 0.5) * dy]).astype(np.float64)
    result = _result(raw, opts, xy, path_length_m(cells, (dx, dy)))
    result.planner = "costmap"
    return result

"""Independent reference implementations of the crossed-cell cost model (issue #10).

Pure Python, numpy and the standard library: nothing here calls `offroad`, so the tests can
compare the Rust core against these functions. `tests/test_reference_costs.py` checks the
functions themselves on inputs whose answers can be worked out by hand.

The model
=========

Grid and frame
    Elevation ``H[row, col]``, row 0 at the top (north). The cell size is ``(dx, dy)`` metres:
    ``dx`` along the columns, ``dy`` along the rows; they may differ. Geometry is done in a
    local metric frame with ``x = col·dx`` growing eastwards and ``y = row·dy`` growing
    southwards (y points down). Cell ``(r, c)`` is the closed square
    ``x ∈ [c·dx, (c+1)·dx]``, ``y ∈ [r·dy, (r+1)·dy]``; its centre is
    ``((c+0.5)·dx, (r+0.5)·dy)``. Points are ``(x, y)`` pairs in this frame, cells
    ``(row, col)`` pairs.

Rates
    Driving one metre on cell ``c`` costs ``w(c) = surface_cost(c)·sec(theta(c))`` (``theta``
    is the slope-angle layer) and carries the risk ``P(c)`` (the potential layer). Entering cell
    ``b`` from cell ``a`` adds the climb term ``k0(b)·max(0, H(b) − H(a))`` (``k0`` is the
    ``slope_penalty`` layer; an undefined rise, NaN, climbs nothing).

Crossed cells of a straight segment P → Q
    The cells whose interior the segment meets with a positive length, in order along the
    segment, each with the length of the segment inside it. They are found exactly: the
    parameters ``t ∈ (0, 1)`` at which the segment meets the vertical lines ``x = k·dx`` and the
    horizontal lines ``y = j·dy`` are sorted and merged when they are within ``TOL`` (1e-12, the
    parameter being relative to the segment), and each piece between consecutive parameters
    lies in one cell (the one containing its midpoint). Nothing is sampled. A segment that
    runs exactly along a grid line (for a positive length) lies between two cells; the length
    of each of its pieces is split half and half between the cell on either side, or given
    entirely to the one in-map cell when the other side is off the map. Touching a cell
    corner (a single point) has zero length and does not make a crossed cell.

Cost of a grid move a → b (centre to centre, any offset)
    Its crossed cells are ``c_0 = a, c_1, …, c_m = b`` with lengths ``L_0 … L_m``:

    * ``terrain = (L_0 + L_m)·w(b) + Σ_{i=1..m−1} L_i·w(c_i) + Σ_{i=1..m} k0(c_i)·max(0, H(c_i) − H(c_{i−1}))``
    * ``risk    = (L_0 + L_m)·P(b) + Σ_{i=1..m−1} L_i·P(c_i)``
    * ``J       = terrain + risk_weight·risk``

    The half cell the move leaves is charged at the rate of the cell it arrives in, so a unit
    move costs exactly the paper's D4 ``w(b)·d + k0(b)·max(0, ΔH)``, a straight two-cell move
    exactly the two unit moves it replaces, and a knight move what it crosses.

Cost of a polyline of arbitrary points
    The same rule per segment: the part of a segment inside its start cell is charged at the
    rate of its end cell, every other crossed cell at its own rate; the climb is summed over
    the whole path's sequence of consecutive crossed cells (a repeated cell climbs nothing).
    A polyline through cell centres therefore costs the sum of its grid moves.

Passability of a grid move
    Every cell of its supercover, the in-map cells whose closed square meets the segment
    (the crossed cells plus the cells only touched at a corner or at an end point), must be
    passable, and ``b`` must be on the map. A diagonal unit move thus needs both orthogonal
    neighbours.

Move sets
    8: the 8 neighbours. 24: those plus the 16 moves of the 5×5 ring, ``(±2, 0)``,
    ``(±2, ±1)``, ``(±2, ±2)``, ``(±1, ±2)`` and ``(0, ±2)``.

Heading limits (each optional; ``None`` is off, the paper's model)
    The DEM gradient ``g = (gx, gy)`` (rise per metre, in the local frame, so ``gy`` is the
    rise southwards) from the paper's 3×3 window:
    ``gx = (east column sum − west column sum)/(6·dx)``,
    ``gy = (south row sum − north row sum)/(6·dy)``; outside the map the border cell is
    replicated, a NaN neighbour is replaced by the centre value (the core's D2 rules), so
    ``slope_percent = 100·hypot(gx, gy)``. For a segment with unit heading ``u`` in the local
    frame, ``pitch% = 100·(g·u)`` (positive uphill along the motion) and
    ``roll% = 100·|gx·u_y − gy·u_x|``. A move or segment is not allowed when on any of its
    crossed cells (start and end cells included) ``pitch > max_pitch_up_percent``,
    ``−pitch > max_pitch_down_percent`` or ``roll > max_roll_percent``. ``roll_penalty`` adds
    ``roll_penalty·(roll%/100)²`` per metre to ``w`` of each crossed cell, charged with the same
    lengths rule (so the start cell's share pays the end cell's roll).

Search
    `dijkstra` runs a directed Dijkstra (heapq) over a move set with these edge costs and
    limits and returns the least ``J`` from a start cell to every cell (``inf`` when
    unreachable); `path_cost` gives the ``J`` of a given cell path.

Conventions chosen here where the issue left room
=================================================

1. A piece of a segment along a grid line is listed by `crossed_cells` as two entries at the
   same position along the segment, the west (or north) cell first, each with half the
   length.
2. Such a segment costs the mean of the costs of the same segment moved an infinitesimal
   distance to either side of the line (the two "strands"). This is the half/half rule for
   the rates and, for the climb, means: the sequence of crossed cells is followed along each
   strand; consecutive polyline segments running along the same grid line form one run and
   keep their side, and the climb is averaged over the (independent, equally likely) sides of
   every run. Averaging the sides keeps a side step between the two strands from being
   charged as a climb.
3. "The cell containing the segment's start point" is the cell of the first piece of the
   segment (the cell the segment leaves its start point into), "the end cell" that of the
   last piece; this decides points lying on cell boundaries. A segment of zero length costs
   nothing and crosses nothing.
4. A segment that has a positive length outside the map raises `OffMapError` in the cost
   functions; `move_allowed` and `polyline_allowed` answer ``False`` for it.
5. The costs (`move_cost`, `polyline_cost`, `path_cost`) do not check passability or the
   heading limits; `move_allowed` and `polyline_allowed` do. `dijkstra` keeps only the edges
   that are allowed and whose ``J`` is finite; a start cell that is impassable has no edges.
6. ``sec θ`` is ``1/cos θ``, exactly 1 at ``θ = 0`` (the core's rule).

A consequence of the start-cell rule, not a choice: a polyline's cost depends on where its
points are. Splitting a segment at a point inside its start cell makes that part pay the start
cell's own rate, so a densely sampled curve pays (nearly) every cell at its own rate while the
grid move along the same line pays its start half at the end cell's rate.
"""

from __future__ import annotations

import heapq
import itertools
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

Cell = tuple[int, int]
Point = tuple[float, float]
CellSize = float | Sequence[float]

#: Tolerance on segment parameters (merging intersections) and on "lies on a grid line".
TOL = 1e-12

#: The 8 neighbours, as (d_row, d_col).
MOVES_8: tuple[Cell, ...] = (
    (-1, -1),
    (-1, 0),
    (-1, 1),
    (0, -1),
    (0, 1),
    (1, -1),
    (1, 0),
    (1, 1),
)
#: The 16 moves of the 5×5 ring.
MOVES_RING: tuple[Cell, ...] = tuple(
    (dr, dc) for dr in range(-2, 3) for dc in range(-2, 3) if max(abs(dr), abs(dc)) == 2
)
#: The 24-move set: the 8 neighbours and the 5×5 ring.
MOVES_24: tuple[Cell, ...] = MOVES_8 + MOVES_RING

LAYER_FIELDS: tuple[str, ...] = (
    "elevation",
    "surface_cost",
    "theta",
    "slope_penalty",
    "potential",
    "impassable",
)


class OffMapError(ValueError):
    """A segment runs (for a positive length) outside the map."""


# --- inputs ---------------------------------------------------------------------------------


def cell_size(cell_size_m: CellSize) -> tuple[float, float]:
    """``(dx, dy)`` in metres from one number (square cells) or a pair; both must be > 0."""
    if isinstance(cell_size_m, int | float | np.number):
        dx = dy = float(cell_size_m)
    else:
        dx, dy = (float(v) for v in cell_size_m)
    if not (math.isfinite(dx) and math.isfinite(dy) and dx > 0 and dy > 0):
        raise ValueError(f"cell sizes must be finite and > 0, got {cell_size_m!r}")
    return dx, dy


@dataclass
class Layers:
    """The layers the cost model reads, numpy arrays of one shape ``(rows, cols)``.

    Only `elevation` is required; the defaults are ``surface_cost = 1``, ``theta = 0``,
    ``slope_penalty = 0``, ``potential = 0`` and nothing impassable. `cell_size_m` is optional
    and used only by `move_allowed` when it is not given a cell size.
    """

    elevation: Any
    surface_cost: Any = None
    theta: Any = None
    slope_penalty: Any = None
    potential: Any = None
    impassable: Any = None
    cell_size_m: tuple[float, float] | None = None
    _gradients: dict[tuple[float, float], tuple[np.ndarray, np.ndarray]] = field(
        default_factory=dict, init=False, repr=False, compare=False
    )

    def __post_init__(self) -> None:
        z = np.asarray(self.elevation, dtype=np.float64)
        if z.ndim != 2 or z.size == 0:
            raise ValueError(f"elevation must be a non-empty 2-D array, got shape {z.shape}")
        self.elevation = z
        for name, default in (
            ("surface_cost", 1.0),
            ("theta", 0.0),
            ("slope_penalty", 0.0),
            ("potential", 0.0),
        ):
            value = getattr(self, name)
            arr = np.full(z.shape, default) if value is None else np.asarray(value, np.float64)
            if arr.shape != z.shape:
                raise ValueError(f"{name} has shape {arr.shape}, elevation {z.shape}")
            setattr(self, name, arr)
        imp = self.impassable
        imp = np.zeros(z.shape, dtype=bool) if imp is None else np.asarray(imp, dtype=bool)
        if imp.shape != z.shape:
            raise ValueError(f"impassable has shape {imp.shape}, elevation {z.shape}")
        self.impassable = imp
        if self.cell_size_m is not None:
            self.cell_size_m = cell_size(self.cell_size_m)

    @property
    def shape(self) -> tuple[int, int]:
        """``(rows, cols)``."""
        rows, cols = self.elevation.shape
        return int(rows), int(cols)

    @classmethod
    def from_terrain(cls, terrain: Any) -> Layers:
        """The layers of an `offroad.Terrain` (or any object with attributes of these names)."""
        kwargs = {name: getattr(terrain, name) for name in LAYER_FIELDS}
        return cls(**kwargs, cell_size_m=getattr(terrain, "cell_size_m", None))

    def gradient(self, cell_size_m: CellSize) -> tuple[np.ndarray, np.ndarray]:
        """`gradient` of the elevation, cached per cell size."""
        key = cell_size(cell_size_m)
        if key not in self._gradients:
            self._gradients[key] = gradient(self.elevation, key)
        return self._gradients[key]


def as_layers(obj: Any) -> Layers:
    """`Layers` from a `Layers`, a mapping of layer names, or an object with layer attributes
    (an `offroad.Terrain`). Convert once when calling the cost functions many times: the
    gradient is cached on the `Layers` object."""
    if isinstance(obj, Layers):
        return obj
    if isinstance(obj, Mapping):
        return Layers(**dict(obj))
    return Layers.from_terrain(obj)


@dataclass(frozen=True)
class HeadingLimits:
    """Heading-dependent slope limits in percent (``None`` = off) and the roll penalty."""

    max_pitch_up_percent: float | None = None
    max_pitch_down_percent: float | None = None
    max_roll_percent: float | None = None
    roll_penalty: float = 0.0

    @property
    def checks(self) -> bool:
        """Whether any limit is on."""
        return any(
            v is not None
            for v in (self.max_pitch_up_percent, self.max_pitch_down_percent, self.max_roll_percent)
        )

    def violated(self, pitch_percent: float, roll_percent: float) -> bool:
        """Whether a cell with this pitch and roll (along the motion) breaks a limit."""
        up, down, roll = (
            self.max_pitch_up_percent,
            self.max_pitch_down_percent,
            self.max_roll_percent,
        )
        return bool(
            (up is not None and pitch_percent > up)
            or (down is not None and -pitch_percent > down)
            or (roll is not None and roll_percent > roll)
        )


def as_limits(obj: Any) -> HeadingLimits:
    """`HeadingLimits` from ``None`` (all off), a `HeadingLimits`, a mapping, or an object with
    attributes of those names (a vehicle); a missing or ``None`` roll penalty is 0."""
    if obj is None:
        return HeadingLimits()
    if isinstance(obj, HeadingLimits):
        return obj
    names = ("max_pitch_up_percent", "max_pitch_down_percent", "max_roll_percent", "roll_penalty")
    if isinstance(obj, Mapping):
        unknown = set(obj) - set(names)
        if unknown:
            raise ValueError(f"unknown heading limit(s) {sorted(unknown)}")
        values: dict[str, Any] = {k: obj.get(k) for k in names}
    else:
        values = {k: getattr(obj, k, None) for k in names}
    values["roll_penalty"] = float(values["roll_penalty"] or 0.0)
    return HeadingLimits(**values)


def cell_centre(cell: Cell, cell_size_m: CellSize) -> Point:
    """The centre ``(x, y)`` of cell ``(row, col)`` in the local frame."""
    dx, dy = cell_size(cell_size_m)
    r, c = cell
    return ((c + 0.5) * dx, (r + 0.5) * dy)


def _as_cell(cell: Iterable[Any]) -> Cell:
    r, c = (int(v) for v in cell)
    return r, c


def _in_map(cell: Cell, shape: tuple[int, int]) -> bool:
    return 0 <= cell[0] < shape[0] and 0 <= cell[1] < shape[1]


# --- geometry -------------------------------------------------------------------------------


def gradient(elevation: Any, cell_size_m: CellSize) -> tuple[np.ndarray, np.ndarray]:
    """The DEM gradient ``(gx, gy)`` of every cell, rise per metre, in the local frame.

    ``gx`` is the rise eastwards, ``gy`` the rise southwards (y down), from the paper's 3×3
    window: ``gx = ((z[r−1,c+1] + z[r,c+1] + z[r+1,c+1]) − (z[r−1,c−1] + z[r,c−1] + z[r+1,c−1]))/(6·dx)``
    and ``gy = ((z[r+1,c−1] + z[r+1,c] + z[r+1,c+1]) − (z[r−1,c−1] + z[r−1,c] + z[r−1,c+1]))/(6·dy)``.
    Outside the map the border cell is replicated; a NaN neighbour is replaced by the centre
    value and a NaN centre gives NaN. ``100·hypot(gx, gy)`` is the paper's slope in percent.
    """
    dx, dy = cell_size(cell_size_m)
    z = np.asarray(elevation, dtype=np.float64)
    rows, cols = z.shape
    pad = np.pad(z, 1, mode="edge")

    def at(dr: int, dc: int) -> np.ndarray:
        w = pad[1 + dr : 1 + dr + rows, 1 + dc : 1 + dc + cols]
        return np.where(np.isnan(w), z, w)

    east = at(-1, 1) + at(0, 1) + at(1, 1)
    west = at(-1, -1) + at(0, -1) + at(1, -1)
    south = at(1, -1) + at(1, 0) + at(1, 1)
    north = at(-1, -1) + at(-1, 0) + at(-1, 1)
    nan = np.isnan(z)
    gx = np.where(nan, np.nan, (east - west) / (6.0 * dx))
    gy = np.where(nan, np.nan, (south - north) / (6.0 * dy))
    return gx, gy


def pitch_roll(gx: Any, gy: Any, heading: Point) -> tuple[Any, Any]:
    """``(pitch%, roll%)`` for a unit heading ``(u_x, u_y)`` in the local frame on cells of
    gradient ``(gx, gy)``: ``100·(g·u)`` (positive uphill) and ``100·|gx·u_y − gy·u_x|``."""
    ux, uy = heading
    return 100.0 * (gx * ux + gy * uy), 100.0 * np.abs(gx * uy - gy * ux)


def _unit(dx_m: float, dy_m: float) -> Point:
    n = math.hypot(dx_m, dy_m)
    return (dx_m / n, dy_m / n)


def move_heading(a: Cell, b: Cell, cell_size_m: CellSize) -> Point:
    """The unit heading ``(u_x, u_y)`` of the grid move a → b in the local frame."""
    dx, dy = cell_size(cell_size_m)
    return _unit((b[1] - a[1]) * dx, (b[0] - a[0]) * dy)


def _near_int(v: float, scale: float) -> int | None:
    k = round(v)
    return int(k) if abs(v - k) <= TOL * scale else None


def _axis_crossings(a0: float, a1: float, ts: list[float]) -> int | None:
    """Append the parameters at which ``a0 + t·(a1 − a0)`` is an integer; when the coordinate
    is constant, append nothing and return the grid line it lies on (or ``None``)."""
    scale = max(1.0, abs(a0), abs(a1))
    if abs(a1 - a0) <= TOL * scale:
        return _near_int(0.5 * (a0 + a1), scale)
    lo, hi = min(a0, a1), max(a0, a1)
    ts.extend((k - a0) / (a1 - a0) for k in range(math.ceil(lo), math.floor(hi) + 1))
    return None


def _cells_at(u: float, v: float, shape: tuple[int, int]) -> set[Cell]:
    """The in-map cells whose closed square contains the point ``(u, v)`` (grid units)."""
    cu = _near_int(u, max(1.0, abs(u)))
    cv = _near_int(v, max(1.0, abs(v)))
    cols = [cu - 1, cu] if cu is not None else [math.floor(u)]
    rows = [cv - 1, cv] if cv is not None else [math.floor(v)]
    return {(r, c) for r in rows for c in cols if _in_map((r, c), shape)}


@dataclass
class _Segment:
    """A segment cut at the grid lines. `strands` holds one cell sequence with the piece
    lengths, or two (west/north side first) when the segment runs along the grid line
    `line`; `knots` are the cut points in grid units; `heading` is the unit heading."""

    strands: list[list[tuple[Cell, float]]]
    line: tuple[str, int] | None
    knots: list[Point]
    heading: Point


def _segment(
    p: Point, q: Point, shape: tuple[int, int], cell: tuple[float, float]
) -> _Segment | None:
    dx, dy = cell
    rows, cols = shape
    px, py = float(p[0]), float(p[1])
    qx, qy = float(q[0]), float(q[1])
    length = math.hypot(qx - px, qy - py)
    if not math.isfinite(length):
        raise ValueError(f"segment {p} -> {q} is not finite")
    if length == 0.0:
        return None
    u0, v0, u1, v1 = px / dx, py / dy, qx / dx, qy / dy
    du, dv = u1 - u0, v1 - v0
    ts: list[float] = []
    col_line = _axis_crossings(u0, u1, ts)  # on the vertical line x = col_line·dx
    row_line = _axis_crossings(v0, v1, ts)  # on the horizontal line y = row_line·dy
    knots_t = [0.0]
    for t in sorted(ts):
        if TOL < t < 1.0 - TOL and t - knots_t[-1] > TOL:
            knots_t.append(t)
    knots_t.append(1.0)
    pieces: list[tuple[float, list[Cell]]] = []
    for ta, tb in itertools.pairwise(knots_t):
        tm = 0.5 * (ta + tb)
        cs = [col_line - 1, col_line] if col_line is not None else [math.floor(u0 + tm * du)]
        rs = [row_line - 1, row_line] if row_line is not None else [math.floor(v0 + tm * dv)]
        options = [(r, c) for r in rs for c in cs if _in_map((r, c), shape)]
        if not options:
            raise OffMapError(f"segment {p} -> {q} leaves the {rows}×{cols} map")
        pieces.append(((tb - ta) * length, options))
    n = len(pieces[0][1])
    strands = [[(options[s], piece) for piece, options in pieces] for s in range(n)]
    line: tuple[str, int] | None = None
    if n == 2:
        line = ("col", col_line) if col_line is not None else ("row", int(row_line or 0))
    knots = [(u0 + t * du, v0 + t * dv) for t in knots_t]
    return _Segment(strands, line, knots, _unit(qx - px, qy - py))


def crossed_cells(
    p: Point, q: Point, shape: tuple[int, int], cell_size_m: CellSize
) -> list[tuple[Cell, float]]:
    """The crossed cells of the segment p → q (local frame, metres) with their lengths (m).

    In order along the segment; a piece along a grid line gives two entries, the west (north)
    cell first, each with half its length (all of it to the in-map one at the map's edge).
    A zero-length segment gives ``[]``; a positive length off the map raises `OffMapError`.
    """
    seg = _segment(p, q, shape, cell_size(cell_size_m))
    if seg is None:
        return []
    if len(seg.strands) == 1:
        return list(seg.strands[0])
    west, east = seg.strands
    return [
        (c, 0.5 * length)
        for (cw, length), (ce, _) in zip(west, east, strict=True)
        for c in (cw, ce)
    ]


def supercover(p: Point, q: Point, shape: tuple[int, int], cell_size_m: CellSize) -> list[Cell]:
    """The in-map cells whose closed square meets the segment p → q, sorted: the crossed
    cells plus those touched only at a corner or at an end point."""
    cell = cell_size(cell_size_m)
    seg = _segment(p, q, shape, cell)
    if seg is None:
        return sorted(_cells_at(p[0] / cell[0], p[1] / cell[1], shape))
    cells = {c for strand in seg.strands for c, _ in strand}
    for u, v in seg.knots:
        cells |= _cells_at(u, v, shape)
    return sorted(cells)


# --- costs ----------------------------------------------------------------------------------


def _sec(theta: float) -> float:
    return 1.0 if theta == 0.0 else 1.0 / math.cos(theta)


def _climb(lay: Layers, a: Cell, b: Cell) -> float:
    rise = float(lay.elevation[b] - lay.elevation[a])
    return float(lay.slope_penalty[b]) * rise if rise > 0.0 else 0.0


class _Rates:
    """Per-metre terrain rate (with the roll penalty for one heading) and risk of a cell."""

    def __init__(self, lay: Layers, cell: tuple[float, float], lim: HeadingLimits, u: Point):
        self.lay, self.u, self.penalty = lay, u, lim.roll_penalty
        self.grad = lay.gradient(cell) if self.penalty else None

    def w(self, c: Cell) -> float:
        lay = self.lay
        rate = float(lay.surface_cost[c]) * _sec(float(lay.theta[c]))
        if self.grad is not None:
            gx, gy = self.grad
            _, roll = pitch_roll(float(gx[c]), float(gy[c]), self.u)
            rate += self.penalty * (roll / 100.0) ** 2
        return rate

    def p(self, c: Cell) -> float:
        return float(self.lay.potential[c])


def move_cost(
    layers: Any,
    a: Cell,
    b: Cell,
    cell_size_m: CellSize,
    risk_weight: float = 0.0,
    limits: Any = None,
) -> tuple[float, float, float]:
    """``(terrain, risk, J)`` of the grid move a → b (cell centre to cell centre).

    The formula of the module docstring, written out directly on `crossed_cells`; `limits`
    contributes only its `roll_penalty` (use `move_allowed` for the limits). ``a == b`` costs 0.
    """
    lay = as_layers(layers)
    cell = cell_size(cell_size_m)
    lim = as_limits(limits)
    a, b = _as_cell(a), _as_cell(b)
    if not (_in_map(a, lay.shape) and _in_map(b, lay.shape)):
        raise OffMapError(f"move {a} -> {b} is not on the {lay.shape} map")
    if a == b:
        return 0.0, 0.0, 0.0
    crossed = crossed_cells(cell_centre(a, cell), cell_centre(b, cell), lay.shape, cell)
    cells = [c for c, _ in crossed]
    lengths = [length for _, length in crossed]
    if cells[0] != a or cells[-1] != b or len(set(cells)) != len(cells):
        raise AssertionError(f"crossed cells of {a} -> {b} are {cells}")
    rates = _Rates(lay, cell, lim, move_heading(a, b, cell))
    m = len(cells) - 1
    terrain = (lengths[0] + lengths[m]) * rates.w(b)
    risk = (lengths[0] + lengths[m]) * rates.p(b)
    for i in range(1, m):
        terrain += lengths[i] * rates.w(cells[i])
        risk += lengths[i] * rates.p(cells[i])
    for i in range(1, m + 1):
        terrain += _climb(lay, cells[i - 1], cells[i])
    return terrain, risk, terrain + risk_weight * risk


def path_cost(
    layers: Any,
    cells: Sequence[Cell],
    cell_size_m: CellSize,
    risk_weight: float = 0.0,
    limits: Any = None,
) -> tuple[float, float, float]:
    """``(terrain, risk, J)`` of a cell path: the sum of `move_cost` over consecutive cells
    (any offsets). Passability and heading limits are not checked (see `move_allowed`)."""
    lay = as_layers(layers)
    terrain = risk = 0.0
    for a, b in itertools.pairwise(cells):
        t, r, _ = move_cost(lay, a, b, cell_size_m, 0.0, limits)
        terrain += t
        risk += r
    return terrain, risk, terrain + risk_weight * risk


def _segments(lay: Layers, points_xy_local: Any, cell: tuple[float, float]) -> list[_Segment]:
    pts = np.asarray(points_xy_local, dtype=np.float64)
    if pts.ndim != 2 or pts.shape[1] != 2:
        raise ValueError(f"points must be an (n, 2) array of (x, y), got shape {pts.shape}")
    segs = []
    for p, q in itertools.pairwise(pts):
        seg = _segment((p[0], p[1]), (q[0], q[1]), lay.shape, cell)
        if seg is not None:
            segs.append(seg)
    return segs


def polyline_cost(
    layers: Any,
    points_xy_local: Any,
    cell_size_m: CellSize,
    risk_weight: float = 0.0,
    limits: Any = None,
) -> tuple[float, float, float]:
    """``(terrain, risk, J)`` of a polyline of arbitrary points ``(x, y)`` in the local frame.

    Per segment: its first piece (in the start cell) at the rate of its last piece's cell,
    the others at their own rate; the climb over the path's whole sequence of crossed cells.
    A segment along a grid line costs the mean of its two sides (docstring, convention 2).
    `limits` contributes only its `roll_penalty` (use `polyline_allowed` for the limits).
    """
    lay = as_layers(layers)
    cell = cell_size(cell_size_m)
    lim = as_limits(limits)
    segs = _segments(lay, points_xy_local, cell)
    terrain = risk = 0.0
    for seg in segs:
        rates = _Rates(lay, cell, lim, seg.heading)
        weight = 1.0 / len(seg.strands)
        for strand in seg.strands:
            end = strand[-1][0]
            for i, (c, length) in enumerate(strand):
                charged = end if i == 0 else c
                terrain += weight * length * rates.w(charged)
                risk += weight * length * rates.p(charged)
    terrain += _climb_along(lay, segs)
    return terrain, risk, terrain + risk_weight * risk


def _climb_along(lay: Layers, segs: list[_Segment], first: Cell | None = None) -> float:
    """The climb over the sequence of crossed cells of `segs` (each one cell, or the two
    sides of a run along a grid line, averaged), after the cell `first` if given."""
    terrain = 0.0
    # The climb: positions along the path, each one cell or the two sides of a run.
    positions: list[tuple[int | None, tuple[Cell, ...]]] = []
    if first is not None:
        positions.append((None, (first,)))
    run = -1
    previous_line: tuple[str, int] | None = None
    for seg in segs:
        if len(seg.strands) == 2:
            if seg.line != previous_line:
                run += 1
                previous_line = seg.line
            west, east = seg.strands
            positions.extend((run, (cw, ce)) for (cw, _), (ce, _) in zip(west, east, strict=True))
        else:
            previous_line = None
            positions.extend((None, (c,)) for c, _ in seg.strands[0])
    for (run_a, cells_a), (run_b, cells_b) in itertools.pairwise(positions):
        if run_a is not None and run_a == run_b:
            terrain += 0.5 * sum(_climb(lay, x, y) for x, y in zip(cells_a, cells_b, strict=True))
        else:
            wa, wb = 1.0 / len(cells_a), 1.0 / len(cells_b)
            terrain += sum(wa * wb * _climb(lay, x, y) for x in cells_a for y in cells_b)
    return terrain


# --- the look-ahead reading: one integral for grid moves and curves ---------------------------


def lookahead_m(heading: Point, cell_size_m: CellSize) -> float:
    """Distance from a cell's centre to its boundary along `heading`: ``0.5 / max(|u_x|/dx,
    |u_y|/dy)`` (half a cell along an axis, half the diagonal along a diagonal)."""
    dx, dy = cell_size(cell_size_m)
    ux, uy = heading
    return 0.5 / max(abs(ux) / dx, abs(uy) / dy)


def _in_rect(p: Point, shape: tuple[int, int], cell: tuple[float, float]) -> bool:
    eps = 1e-12 * max(shape[0] * cell[1], shape[1] * cell[0])
    return -eps <= p[0] <= shape[1] * cell[0] + eps and -eps <= p[1] <= shape[0] * cell[1] + eps


def _rect_interval(p: Point, q: Point, shape: tuple[int, int], cell: tuple[float, float]):
    """The parameter interval [t0, t1] of p + t(q - p), t in [0, 1], inside the map (or None)."""
    lo, hi = 0.0, 1.0
    for a, b, top in ((p[0], q[0], shape[1] * cell[0]), (p[1], q[1], shape[0] * cell[1])):
        d = b - a
        if d == 0.0:
            if not (0.0 <= a <= top):
                return None
            continue
        t_a, t_b = (0.0 - a) / d, (top - a) / d
        lo, hi = max(lo, min(t_a, t_b)), min(hi, max(t_a, t_b))
    return (lo, hi) if hi - lo > TOL else None


def curve_cost(
    layers: Any,
    points_xy_local: Any,
    cell_size_m: CellSize,
    risk_weight: float = 0.0,
    limits: Any = None,
) -> tuple[float, float, float]:
    """``(terrain, risk, J)`` of a polyline under the look-ahead reading of D4 (v2).

    The rate at a point p driven with heading u is that of the cell containing the
    look-ahead point p + h(u)·u (`lookahead_m`); where that point is off the map, the cell
    containing p itself. Integrated exactly segment by segment (each segment's look-ahead
    path is the segment shifted by h(u)·u); the climb over the sequence of rate cells,
    starting at the cell of the first point. On cell centres this equals `path_cost`; it
    does not change when a segment is cut into collinear pieces.
    """
    lay = as_layers(layers)
    cell = cell_size(cell_size_m)
    lim = as_limits(limits)
    pts = np.asarray(points_xy_local, dtype=np.float64)
    if pts.ndim != 2 or pts.shape[1] != 2 or len(pts) == 0:
        raise ValueError(f"points must be a non-empty (n, 2) array, got shape {pts.shape}")
    first = _cells_at(pts[0][0] / cell[0], pts[0][1] / cell[1], lay.shape)
    if not first:
        raise OffMapError(f"the first point {tuple(pts[0])} is off the map")
    terrain = risk = 0.0
    pieces: list[_Segment] = []
    for p0, q0 in itertools.pairwise(pts):
        p, q = (float(p0[0]), float(p0[1])), (float(q0[0]), float(q0[1]))
        length = math.hypot(q[0] - p[0], q[1] - p[1])
        if length == 0.0:
            continue
        u = _unit(q[0] - p[0], q[1] - p[1])
        h = lookahead_m(u, cell)
        ps, qs = (p[0] + h * u[0], p[1] + h * u[1]), (q[0] + h * u[0], q[1] + h * u[1])
        inside = _rect_interval(ps, qs, lay.shape, cell)
        # Sub-ranges of t: look-ahead in the map (shifted), else the point's own cell.
        spans = []
        if inside is None:
            spans.append((0.0, 1.0, False))
        else:
            t0, t1 = inside
            if t0 > TOL:
                spans.append((0.0, t0, False))
            spans.append((t0, t1, True))
            if t1 < 1.0 - TOL:
                spans.append((t1, 1.0, False))
        for ta, tb, shifted in spans:
            a_, b_ = (ps, qs) if shifted else (p, q)
            sa = (a_[0] + ta * (b_[0] - a_[0]), a_[1] + ta * (b_[1] - a_[1]))
            sb = (a_[0] + tb * (b_[0] - a_[0]), a_[1] + tb * (b_[1] - a_[1]))
            seg = _segment(sa, sb, lay.shape, cell)
            if seg is None:
                continue
            pieces.append(seg)
            rates = _Rates(lay, cell, lim, u)
            weight = 1.0 / len(seg.strands)
            for strand in seg.strands:
                for c, piece in strand:
                    terrain += weight * piece * rates.w(c)
                    risk += weight * piece * rates.p(c)
    terrain += _climb_along(lay, pieces, first=min(first))
    return terrain, risk, terrain + risk_weight * risk


# --- passability and heading limits ---------------------------------------------------------


def _limits_ok(
    lay: Layers,
    cells: Iterable[Cell],
    heading: Point,
    cell: tuple[float, float],
    lim: HeadingLimits,
) -> bool:
    gx, gy = lay.gradient(cell)
    for c in cells:
        pitch, roll = pitch_roll(float(gx[c]), float(gy[c]), heading)
        if lim.violated(pitch, roll):
            return False
    return True


def move_allowed(
    layers: Any, a: Cell, b: Cell, limits: Any = None, cell_size_m: CellSize | None = None
) -> bool:
    """Whether the grid move a → b is allowed: a and b on the map, every supercover cell
    passable and, when a heading limit is on, no crossed cell beyond a limit for the move's
    heading. The limits need the cell size: `cell_size_m`, else the layers' own."""
    lay = as_layers(layers)
    lim = as_limits(limits)
    a, b = _as_cell(a), _as_cell(b)
    if not (_in_map(a, lay.shape) and _in_map(b, lay.shape)):
        return False
    # Which cells a centre-to-centre segment meets does not depend on the cell size.
    pa, pb = cell_centre(a, 1.0), cell_centre(b, 1.0)
    if any(lay.impassable[c] for c in supercover(pa, pb, lay.shape, 1.0)):
        return False
    if not lim.checks or a == b:
        return True
    size = cell_size_m if cell_size_m is not None else lay.cell_size_m
    if size is None:
        raise ValueError(
            "heading limits need a cell size: pass cell_size_m or set it on the layers"
        )
    cell = cell_size(size)
    crossed = [c for c, _ in crossed_cells(pa, pb, lay.shape, 1.0)]
    return _limits_ok(lay, crossed, move_heading(a, b, cell), cell, lim)


def polyline_allowed(
    layers: Any, points_xy_local: Any, cell_size_m: CellSize, limits: Any = None
) -> bool:
    """Whether a polyline is allowed: on the map, every segment's supercover passable and,
    when a limit is on, no crossed cell of a segment beyond a limit for its heading."""
    lay = as_layers(layers)
    cell = cell_size(cell_size_m)
    lim = as_limits(limits)
    pts = np.asarray(points_xy_local, dtype=np.float64)
    try:
        segs = _segments(lay, pts, cell)
        for p in pts:
            if not _cells_at(p[0] / cell[0], p[1] / cell[1], lay.shape):
                return False
        for p, q in itertools.pairwise(pts):
            if any(lay.impassable[c] for c in supercover(tuple(p), tuple(q), lay.shape, cell)):
                return False
    except OffMapError:
        return False
    if not lim.checks:
        return True
    return all(
        _limits_ok(lay, [c for strand in seg.strands for c, _ in strand], seg.heading, cell, lim)
        for seg in segs
    )


def polyline_extremes(layers: Any, points_xy_local: Any, cell_size_m: CellSize) -> dict[str, float]:
    """The largest uphill pitch, downhill pitch and roll (percent, each ≥ 0) over the crossed
    cells of every segment of a polyline, each for that segment's heading."""
    lay = as_layers(layers)
    cell = cell_size(cell_size_m)
    gx, gy = lay.gradient(cell)
    up = down = roll_max = 0.0
    for seg in _segments(lay, points_xy_local, cell):
        for c in {c for strand in seg.strands for c, _ in strand}:
            pitch, roll = pitch_roll(float(gx[c]), float(gy[c]), seg.heading)
            up, down, roll_max = max(up, pitch), max(down, -pitch), max(roll_max, roll)
    return {
        "max_pitch_up_percent": up,
        "max_pitch_down_percent": down,
        "max_roll_percent": roll_max,
    }


# --- search ---------------------------------------------------------------------------------


def _moves(moves: int | Iterable[Cell]) -> tuple[Cell, ...]:
    if isinstance(moves, int):
        if moves == 8:
            return MOVES_8
        if moves == 24:
            return MOVES_24
        raise ValueError(f"moves must be 8, 24 or a list of (d_row, d_col), got {moves}")
    out = tuple(_as_cell(m) for m in moves)
    if (0, 0) in out:
        raise ValueError("(0, 0) is not a move")
    return out


def directed_edges(
    layers: Any,
    cell_size_m: CellSize,
    moves: int | Iterable[Cell] = 24,
    risk_weight: float = 0.0,
    limits: Any = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Every allowed directed edge of the move set: ``(source, target, J)``, cells as
    row-major flat indices. The same rule as `move_cost` and `move_allowed`, vectorised over
    the sources of each move (the crossed cells of a move are the same offsets everywhere)."""
    lay = as_layers(layers)
    cell = cell_size(cell_size_m)
    lim = as_limits(limits)
    rows, cols = lay.shape
    theta = lay.theta
    base = lay.surface_cost * np.where(theta == 0.0, 1.0, 1.0 / np.cos(theta))
    gx, gy = lay.gradient(cell)
    flat = np.arange(rows * cols).reshape(rows, cols)
    out_src, out_dst, out_j = [], [], []
    for dr, dc in _moves(moves):
        r0, r1 = max(0, -dr), rows - max(0, dr)
        c0, c1 = max(0, -dc), cols - max(0, dc)
        if r1 <= r0 or c1 <= c0:
            continue
        # The move's pattern, from the source a0 on its own bounding box.
        box = (abs(dr) + 1, abs(dc) + 1)
        a0 = (max(0, -dr), max(0, -dc))
        pa, pb = cell_centre(a0, cell), cell_centre((a0[0] + dr, a0[1] + dc), cell)
        crossed = crossed_cells(pa, pb, box, cell)
        offsets = [(c[0] - a0[0], c[1] - a0[1]) for c, _ in crossed]
        lengths = [length for _, length in crossed]
        cover = [(c[0] - a0[0], c[1] - a0[1]) for c in supercover(pa, pb, box, cell)]
        u = move_heading((0, 0), (dr, dc), cell)

        def at(
            arr: np.ndarray, off: Cell, r0: int = r0, r1: int = r1, c0: int = c0, c1: int = c1
        ) -> np.ndarray:
            return arr[r0 + off[0] : r1 + off[0], c0 + off[1] : c1 + off[1]]

        ok = np.ones((r1 - r0, c1 - c0), dtype=bool)
        for off in cover:
            ok &= ~at(lay.impassable, off)
        rate = base
        if lim.roll_penalty:
            rate = base + lim.roll_penalty * (gx * u[1] - gy * u[0]) ** 2
        if lim.checks:
            pitch, roll = pitch_roll(gx, gy, u)
            bad = np.zeros(lay.shape, dtype=bool)
            if lim.max_pitch_up_percent is not None:
                bad |= pitch > lim.max_pitch_up_percent
            if lim.max_pitch_down_percent is not None:
                bad |= -pitch > lim.max_pitch_down_percent
            if lim.max_roll_percent is not None:
                bad |= roll > lim.max_roll_percent
            for off in offsets:
                ok &= ~at(bad, off)
        m = len(offsets) - 1
        terrain = (lengths[0] + lengths[m]) * at(rate, offsets[m])
        risk = (lengths[0] + lengths[m]) * at(lay.potential, offsets[m])
        for i in range(1, m):
            terrain = terrain + lengths[i] * at(rate, offsets[i])
            risk = risk + lengths[i] * at(lay.potential, offsets[i])
        for i in range(1, m + 1):
            rise = at(lay.elevation, offsets[i]) - at(lay.elevation, offsets[i - 1])
            with np.errstate(invalid="ignore"):
                climbs = rise > 0.0
            terrain = terrain + np.where(climbs, at(lay.slope_penalty, offsets[i]) * rise, 0.0)
        j = terrain + risk_weight * risk
        ok &= np.isfinite(j)
        src = at(flat, (0, 0))[ok]
        out_src.append(src)
        out_dst.append(src + dr * cols + dc)
        out_j.append(j[ok])
    if not out_src:
        empty = np.zeros(0, dtype=np.int64)
        return empty, empty.copy(), np.zeros(0)
    return np.concatenate(out_src), np.concatenate(out_dst), np.concatenate(out_j)


def dijkstra(
    layers: Any,
    start: Cell,
    cell_size_m: CellSize,
    moves: int | Iterable[Cell] = 24,
    risk_weight: float = 0.0,
    limits: Any = None,
    *,
    return_predecessors: bool = False,
) -> np.ndarray | tuple[np.ndarray, np.ndarray]:
    """The least ``J`` from `start` to every cell (``inf`` when unreachable), a directed
    Dijkstra (heapq) over `directed_edges`. With `return_predecessors`, also the flat index of
    each cell's predecessor on one optimal path (−1 for the start and unreachable cells)."""
    lay = as_layers(layers)
    rows, cols = lay.shape
    start = _as_cell(start)
    if not _in_map(start, lay.shape):
        raise OffMapError(f"start {start} is not on the {lay.shape} map")
    src, dst, w = directed_edges(lay, cell_size_m, moves, risk_weight, limits)
    order = np.argsort(src, kind="stable")
    src, dst, w = src[order], dst[order], w[order]
    n = rows * cols
    indptr = np.searchsorted(src, np.arange(n + 1)).tolist()
    targets, weights = dst.tolist(), w.tolist()
    dist = [math.inf] * n
    pred = [-1] * n
    done = [False] * n
    s = start[0] * cols + start[1]
    dist[s] = 0.0
    heap = [(0.0, s)]
    while heap:
        d, v = heapq.heappop(heap)
        if done[v]:
            continue
        done[v] = True
        for e in range(indptr[v], indptr[v + 1]):
            t = targets[e]
            nd = d + weights[e]
            if nd < dist[t]:
                dist[t] = nd
                pred[t] = v
                heapq.heappush(heap, (nd, t))
    out = np.array(dist).reshape(rows, cols)
    if return_predecessors:
        return out, np.array(pred).reshape(rows, cols)
    return out


def path_from_predecessors(predecessors: np.ndarray, start: Cell, goal: Cell) -> list[Cell] | None:
    """The cell path from `start` to `goal` read back from `dijkstra`'s predecessors, or
    ``None`` when `goal` is unreachable."""
    rows, cols = predecessors.shape
    start, goal = _as_cell(start), _as_cell(goal)
    flat = predecessors.ravel()
    path = [goal]
    v = goal[0] * cols + goal[1]
    while path[-1] != start:
        v = int(flat[v])
        if v < 0:
            return None
        path.append((v // cols, v % cols))
        if len(path) > rows * cols:
            raise AssertionError("predecessor cycle")
    return path[::-1]

"""The halo of a tile: how many cells beyond its edge a tile must see so that every
layer of every cell inside it is what the whole map gives (docs/tiled.md, "The halo").

A layer of cell ``p`` depends on the DEM only through:

- the 3×3 window of ``p`` (:data:`WINDOW_RADIUS` = 1 cell): ``slope_percent``,
  ``theta``, ``sigma``, ``roughness``, hence ``impassable`` (slope over the max
  gradeability) and ``undulating`` (passable and the measure over ``T``) (D2, D5);
- nothing beyond ``p`` itself: ``elevation``, ``surface``, ``rolling_resistance``
  (sampled at ``p``'s row-major index of the *whole* map: :mod:`offroad.tiled.sampling`),
  ``surface_cost``, ``slope_penalty`` (D3);
- the hazard masks of the cells ``q`` with ``d(p, q) ≤ ρ`` (Eq. 8, D6): the potential.
  The core's kernel of radius ``ρ`` spans ``half`` cells along an axis, the largest
  ``h`` with ``h·side ≤ ρ`` (``side`` = ``dy`` for rows, ``dx`` for columns), and a
  hazard mask at ``q`` needs ``q``'s own 3×3 window.

So the potential reaches furthest, through the chain window → obstacle mask →
potential: ``halo = max(half(ρ_obs), half(ρ_und)) + WINDOW_RADIUS`` cells per axis.
Beyond ``ρ`` the kernel is exactly 0 (``d ≤ ρ`` in Eq. 8; the core's summed-area test
uses the same ``half`` box), so no layer has unbounded reach.

>>> from offroad import CostParams
>>> halo_cells((1.0, 1.0), CostParams())   # rho_obs = 20 m on 1 m cells: 20 + 1
Halo(rows=21, cols=21)
>>> halo_cells((1.3, 0.7), CostParams())   # 15·1.3 ≤ 20 < 16·1.3; 28·0.7 ≤ 20 < 29·0.7
Halo(rows=29, cols=16)
>>> halo_cells((30.0, 30.0), CostParams())  # radii below one cell: the window alone
Halo(rows=1, cols=1)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from offroad.config import CostParams

__all__ = ["WINDOW_RADIUS", "Halo", "halo_cells", "kernel_half_extent"]

#: Reach of the 3×3 windows of the slope (D2) and of the undulation measures (D5).
WINDOW_RADIUS = 1


@dataclass(frozen=True)
class Halo:
    """Cells a tile shares with its neighbours, per axis."""

    rows: int
    cols: int

    def depth(self) -> dict[int, int]:
        """The ``depth`` of :func:`dask.array.map_overlap` (axis 0 rows, axis 1 columns)."""
        return {0: self.rows, 1: self.cols}


def _axis_step(h: int, side: float) -> float:
    """The core's metric length of ``h`` cells along one axis (``CellSize::step_m(h, 0)``)."""
    y = float(h) * side
    return math.sqrt(y * y)


def kernel_half_extent(rho: float, side: float) -> int:
    """Largest ``h`` with ``h·side ≤ rho``: the half extent, in cells, of the core's
    potential kernel along an axis of cells ``side`` metres long (the same floor and
    the same arithmetic as ``RadialKernel::new`` in ``terrain/kernel.rs``).

    >>> kernel_half_extent(3.0, 1.0), kernel_half_extent(20.0, 1.3), kernel_half_extent(0.5, 1.0)
    (3, 15, 0)
    """
    h = max(math.floor(rho / side), 0)
    while h > 0 and _axis_step(h, side) > rho:
        h -= 1
    while _axis_step(h + 1, side) <= rho:
        h += 1
    return h


def halo_cells(cell_size_m: tuple[float, float], params: CostParams) -> Halo:
    """The halo of the layers of ``params`` on cells of ``cell_size_m = (dx, dy)`` metres:
    ``max(half(ρ_obs), half(ρ_und)) + 1`` cells along each axis (see the module doc)."""
    dx, dy = (float(v) for v in cell_size_m)
    radii = (float(params.rho_obs_m), float(params.rho_und_m))
    rows = max(kernel_half_extent(rho, dy) for rho in radii) + WINDOW_RADIUS
    cols = max(kernel_half_extent(rho, dx) for rho in radii) + WINDOW_RADIUS
    return Halo(rows=rows, cols=cols)

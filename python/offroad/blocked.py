"""Why a cell is blocked, read from the terrain layers: the reasons `offroad.plan`,
`offroad.plan_route` and the command line give for a start, goal or via point on an
impassable cell (nodata, water, an obstacle, too steep) or inside the vehicle's
footprint of one (the nearest impassable cell and why it is blocked).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from offroad.config import OBSTACLE_CODE, WATER_CODE, Vehicle

if TYPE_CHECKING:
    from offroad.terrain import Terrain

__all__ = ["blocked_reason", "nearest_blocked", "why_impassable"]


def why_impassable(
    terrain: Terrain,
    cell: tuple[int, int],
    vehicle: Vehicle | None = None,
    inflate: bool = False,
) -> str | None:
    """Why ``cell`` is blocked, read from the terrain layers (``None`` if it is not):
    nodata (no elevation), water (surface code 6, e.g. a land-cover water class, or
    below ``water_level_m``), an obstacle (surface code 7, e.g. an impassable land-cover
    class, or the obstacle mask: ``obstacles=`` / ``--obstacles`` /
    ``--obstacles-vector``), too steep (the slope against ``max_gradeability_percent``,
    with the cell size it was measured on), or, with ``inflate``, within the vehicle's
    clearance of an impassable cell (the nearest one and why it is blocked). Rough
    (undulating) cells are never blocked: they only raise the potential field (D5).

    >>> import numpy as np, offroad
    >>> z = np.zeros((12, 12)); z[0, 0] = np.nan
    >>> t = offroad.Terrain(offroad.Dem(z))
    >>> why_impassable(t, (0, 0)), why_impassable(t, (5, 5))
    ('nodata (no elevation)', None)
    >>> why_impassable(t, (0, 1), inflate=True)
    "within the vehicle's clearance (1 m) of the impassable cell (0, 0), 0.5 m away: nodata (no elevation)"
    """
    r, c = int(cell[0]), int(cell[1])
    if bool(terrain.impassable[r, c]):
        return blocked_reason(terrain, r, c)
    if inflate:
        v = Vehicle() if vehicle is None else vehicle
        need = v.required_clearance_m
        near = nearest_blocked(terrain, r, c, need)
        if near is not None:
            (br, bc), d = near
            return (
                f"within the vehicle's clearance ({need:g} m) of the impassable cell "
                f"({br}, {bc}), {d:.3g} m away: {blocked_reason(terrain, br, bc)}"
            )
    return None


def blocked_reason(terrain: Terrain, r: int, c: int) -> str:
    """The causes of impassable cell (r, c), joined (see `why_impassable`)."""
    p = terrain.params
    z = float(terrain.elevation[r, c])
    reasons = []
    if np.isnan(z):
        reasons.append("nodata (no elevation)")
    code = int(terrain.surface[r, c])
    if code == WATER_CODE:
        reasons.append("water (surface code 6)")
    elif p.water_level_m is not None and z < p.water_level_m:
        reasons.append(f"water (elevation {z:g} m below the water level {p.water_level_m:g} m)")
    if code == OBSTACLE_CODE:
        reasons.append("an obstacle (surface code 7)")
    slope = float(terrain.slope_percent[r, c])
    if slope > p.max_gradeability_percent:
        dx, dy = terrain.cell_size_m
        reasons.append(
            f"too steep (slope {slope:.1f} % > the gradeability limit "
            f"{p.max_gradeability_percent:g} %, on {dx:g} x {dy:g} m cells)"
        )
    return ", ".join(reasons) if reasons else "an obstacle (the obstacle mask)"


def nearest_blocked(
    terrain: Terrain, r: int, c: int, within_m: float
) -> tuple[tuple[int, int], float] | None:
    """The impassable cell whose square is nearest to the centre of (r, c), and that
    distance in metres, when it is closer than `within_m` (the footprint test of
    `inflated_mask`, up to its 1e-9 m tolerance)."""
    dx, dy = terrain.cell_size_m
    rows, cols = terrain.shape
    kr, kc = int(np.ceil(within_m / dy)) + 1, int(np.ceil(within_m / dx)) + 1
    r0, r1, c0, c1 = max(r - kr, 0), min(r + kr + 1, rows), max(c - kc, 0), min(c + kc + 1, cols)
    br, bc = np.nonzero(terrain.impassable[r0:r1, c0:c1])
    if len(br) == 0:
        return None
    br, bc = br + r0, bc + c0
    # Centre to square: the gap along each axis beyond half a cell.
    ex = np.maximum(np.abs(bc - c) * dx - 0.5 * dx, 0.0)
    ey = np.maximum(np.abs(br - r) * dy - 0.5 * dy, 0.0)
    d = np.hypot(ex, ey)
    k = int(np.argmin(d))
    if d[k] >= within_m - 1e-9:
        return None
    return (int(br[k]), int(bc[k])), float(d[k])

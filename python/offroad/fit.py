"""Warnings for settings that do not fit the DEM's cell size (docs/terrain.md,
"Settings that fit the cell size").

The cost model's defaults are the paper's, made for 1 m cells. On a 10 m or a 30″
DEM they silently turn most of the map into hazards; :func:`check_terrain` (called
by :class:`~offroad.terrain.Terrain` once its layers are built) says so with a
:class:`FitWarning` naming the parameter and a value that fits. Each rule follows
from how the layer is computed:

- **the undulation window** (``undulation_method="sigma"``): the σ of the 3×3
  window of a plain slope of gradient ``g`` on cells of ``dx × dy`` metres is up
  to ``g·max(dx, dy)·√(2/3)`` (the nine elevations of a plane spread ``±g·d``),
  so on coarse cells hillsides are "undulating" for being slopes. σ² splits
  exactly into the plane's part and ``roughness²`` (the residual of the fitted
  plane), so a cell whose plane part ``√(σ² − roughness²)`` alone exceeds ``T``
  while its roughness does not is undulating only for its slope. When that holds
  for more than 10 % of the passable cells (of at least :data:`MIN_CELLS`),
  ``roughness`` fits the cell size and σ does not.
- **the threshold** ``undulation_threshold_m``: undulation marks exceptional
  cells (bumps, moguls, pits). When it marks more than half of the passable cells
  of the DEM (at least :data:`MIN_CELLS` of them), each of those cells carries the
  potential's own-cell term (about 5·10⁵) and the field saturates; the suggested
  value is the 90th percentile of the undulation measure on the passable cells,
  so that about one cell in ten is undulating.
- **the radii** ``rho_obs_m`` and ``rho_und_m``: a hazard's potential reaches the
  cells whose centres lie within ``ρ`` (``d ≤ ρ``, Eq. 8). Below the diagonal
  ``hypot(dx, dy)`` it misses some of the 8 neighbours (below ``min(dx, dy)``
  all of them) and the planners feel no repulsion before they step next to the
  hazard; the suggested value is ``2·max(dx, dy)``, which reaches every
  neighbour with a field that still falls off across it.

Every warning has two wordings: ``str(w)`` names the Python parameter
(``CostParams(rho_und_m=20)``), :meth:`FitWarning.cli_text` the command-line
option (``--rho-und-m 20``); the ``offroad`` command prints the latter.

>>> import numpy as np, warnings, offroad
>>> with warnings.catch_warnings(record=True) as seen:
...     warnings.simplefilter("always")
...     _ = offroad.Terrain(offroad.Dem(np.zeros((20, 20)), cell_size_m=10.0))
>>> sorted(w.message.parameter for w in seen)
['rho_und_m']
"""

from __future__ import annotations

import math
import warnings
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from offroad.terrain import Terrain

__all__ = [
    "MIN_CELLS",
    "CellSizeWarning",
    "FitWarning",
    "check_terrain",
    "cli_option",
    "misfits",
    "nice_ceil",
]

#: Fewest passable cells on which the undulating fraction is judged: a fraction
#: over a handful of cells says nothing about the DEM.
MIN_CELLS = 100
#: Above this fraction of passable cells marked undulating only for their slope,
#: ``sigma`` does not fit the cell size.
MAX_SLOPE_ONLY_FRACTION = 0.1
#: Above this fraction of passable cells "undulating" is not exceptional any more.
MAX_UNDULATING_FRACTION = 0.5
#: The suggested threshold leaves about this fraction undulating.
SUGGESTED_UNDULATING_FRACTION = 0.1


def cli_option(parameter: str) -> str:
    """The command-line option of a parameter: ``rho_und_m`` → ``--rho-und-m``.

    >>> cli_option("undulation_threshold_m")
    '--undulation-threshold-m'
    """
    return "--" + parameter.replace("_", "-")


def nice_ceil(value: float) -> float:
    """``value`` rounded up to two significant digits (a value a user would type).

    >>> nice_ceil(0.04321), nice_ceil(28.28), nice_ceil(20.0), nice_ceil(1234.5)
    (0.044, 29.0, 20.0, 1300.0)
    """
    if value <= 0 or not math.isfinite(value):
        return value
    scale = 10.0 ** (math.floor(math.log10(value)) - 1)
    return float(round(math.ceil(round(value / scale, 9)) * scale, 12))


def _fmt(value: object) -> str:
    if isinstance(value, float):
        return f"{value:g}"
    return str(value)


class FitWarning(UserWarning):
    """A setting of the cost model that does not fit the DEM's cell size.

    ``parameter`` is the :class:`~offroad.CostParams` field, ``suggested`` a value
    that fits, ``reason`` why the current one does not (with ``{name}`` where the
    parameter is named, so each wording names it its own way).
    """

    def __init__(self, parameter: str, suggested: object, reason: str) -> None:
        self.parameter = parameter
        self.suggested = suggested
        self.reason = reason
        super().__init__(self.api_text())

    def api_text(self) -> str:
        """The Python wording: ``… use CostParams(rho_und_m=20)``."""
        value = repr(self.suggested) if isinstance(self.suggested, str) else _fmt(self.suggested)
        return (
            f"{self.reason.format(name=self.parameter)}; use CostParams({self.parameter}={value})"
        )

    def cli_text(self) -> str:
        """The command-line wording: ``… use --rho-und-m 20``."""
        option = cli_option(self.parameter)
        return f"{self.reason.format(name=option)}; use {option} {_fmt(self.suggested)}"


class CellSizeWarning(UserWarning):
    """A DEM file that carries no cell size, read as 1 m cells.

    ``path`` is the file; the Python wording suggests ``load_dem(path,
    cell_size_m=...)``, :meth:`cli_text` the ``--cell-size-m`` option.
    """

    def __init__(self, path: str, what: str) -> None:
        self.path = path
        self.what = what
        super().__init__(
            f"{path}: {what} carries no cell size; assuming 1 m cells "
            "(pass load_dem(path, cell_size_m=...) to say what they are)"
        )

    def cli_text(self) -> str:
        """The command-line wording, naming ``--cell-size-m``."""
        return (
            f"{self.path}: {self.what} carries no cell size; assuming 1 m cells "
            "(give --cell-size-m to say what they are)"
        )


class GeographicScaleWarning(UserWarning):
    """A DEM in a geographic CRS whose east-west cell size differs, at its top or
    bottom row, from the one at its centre latitude by more than
    :data:`GEOGRAPHIC_SCALE_TOLERANCE`.

    The cells of a DEM are one size in metres (``Dem.cell_size_m``, at the centre
    latitude), so lengths and costs of moves along the rows are off there by that
    much; ``load_dem(path, reproject="utm")`` (``--reproject utm``) gives metre-true
    cells. ``top_m``, ``centre_m``, ``bottom_m`` are the east-west cell sizes in
    metres at those rows (WGS84), ``worst`` the largest relative difference.
    """

    def __init__(self, path: str, top_m: float, centre_m: float, bottom_m: float) -> None:
        self.path = path
        self.top_m, self.centre_m, self.bottom_m = top_m, centre_m, bottom_m
        self.worst = max(abs(top_m / centre_m - 1.0), abs(bottom_m / centre_m - 1.0))
        super().__init__(
            f"{self._what()}; load it with load_dem(path, reproject='utm') or warp it "
            "(gdalwarp -t_srs EPSG:326xx, its UTM zone) for metre-true cells"
        )

    def _what(self) -> str:
        return (
            f"{self.path}: geographic DEM: its cells are taken as {self.centre_m:.6g} m "
            f"east-west (the centre latitude), but they are {self.top_m:.6g} m at the top "
            f"row and {self.bottom_m:.6g} m at the bottom row, so east-west lengths and "
            f"costs are up to {100.0 * self.worst:.2g} % off there"
        )

    def cli_text(self) -> str:
        """The command-line wording, naming ``--reproject``."""
        return (
            f"{self._what()}; give --reproject utm (or, for --tiled, warp it first: "
            "gdalwarp -t_srs EPSG:326xx) for metre-true cells"
        )


#: The relative east-west cell size change (top or bottom row against the centre)
#: above which :func:`offroad.load_dem` warns (:class:`GeographicScaleWarning`).
GEOGRAPHIC_SCALE_TOLERANCE = 0.005


def _measure(terrain: Terrain) -> np.ndarray:
    method = terrain.params.undulation_method
    return np.asarray(terrain.roughness if method == "roughness" else terrain.sigma)


def misfits(terrain: Terrain) -> list[FitWarning]:
    """The :class:`FitWarning` of every setting of ``terrain.params`` that does not
    fit ``terrain``'s cell size or DEM (the rules of the module docstring)."""
    p = terrain.params
    dx, dy = terrain.cell_size_m
    found: list[FitWarning] = []
    passable = ~np.asarray(terrain.impassable)
    n = int(passable.sum())
    if n >= MIN_CELLS and p.undulation_method == "sigma":
        sigma = np.asarray(terrain.sigma)[passable]
        rough = np.asarray(terrain.roughness)[passable]
        # σ² = σ_plane² + roughness² exactly: the plane's part alone exceeds T while
        # what the plane cannot explain does not.
        with np.errstate(invalid="ignore"):
            plane = np.sqrt(np.maximum(sigma**2 - rough**2, 0.0))
        t = p.undulation_threshold_m
        slope_only = float(np.mean((plane > t) & ~(rough > t)))
        if slope_only > MAX_SLOPE_ONLY_FRACTION:
            g = p.max_gradeability_percent / 100.0
            sigma_slope = g * max(dx, dy) * math.sqrt(2.0 / 3.0)
            found.append(
                FitWarning(
                    "undulation_method",
                    "roughness",
                    f"{{name}} 'sigma' marks {slope_only:.0%} of the passable cells undulating "
                    f"only for being slopes (a plane fits their 3x3 window to within the "
                    f"{p.undulation_threshold_m:g} m threshold; on {dx:g} x {dy:g} m cells a "
                    f"{p.max_gradeability_percent:g} % slope alone has sigma {sigma_slope:.3g} m)",
                )
            )
    if n >= MIN_CELLS:
        fraction = float(np.asarray(terrain.undulating)[passable].mean())
        if fraction > MAX_UNDULATING_FRACTION:
            m = _measure(terrain)[passable]
            m = m[np.isfinite(m)]
            q = float(np.quantile(m, 1.0 - SUGGESTED_UNDULATING_FRACTION)) if m.size else 0.0
            suggested = nice_ceil(q)
            if suggested > p.undulation_threshold_m:
                found.append(
                    FitWarning(
                        "undulation_threshold_m",
                        suggested,
                        f"{{name}} = {p.undulation_threshold_m:g} m marks {fraction:.0%} of the "
                        f"passable cells undulating ({p.undulation_method} on {dx:g} x {dy:g} m "
                        f"cells), so the potential field saturates",
                    )
                )
    diagonal = math.hypot(dx, dy)
    for name in ("rho_obs_m", "rho_und_m"):
        rho = float(getattr(p, name))
        if rho < diagonal:
            reach = "no neighbouring cell" if rho < min(dx, dy) else "only some of the 8 neighbours"
            found.append(
                FitWarning(
                    name,
                    nice_ceil(2.0 * max(dx, dy)),
                    f"{{name}} = {rho:g} m reaches {reach} of a hazard on {dx:g} x {dy:g} m "
                    f"cells (the diagonal neighbour is {diagonal:.3g} m away)",
                )
            )
    return found


def check_terrain(terrain: Terrain, stacklevel: int = 3) -> None:
    """Issues a :class:`FitWarning` for each of :func:`misfits` (``Terrain`` calls it)."""
    for w in misfits(terrain):
        warnings.warn(w, stacklevel=stacklevel)

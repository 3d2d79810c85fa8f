"""Land cover: a raster of land-cover class codes (any CRS and resolution) turned
into offroad's surface codes and obstacles on the DEM grid.

A *class table* maps each land-cover code to an offroad surface class: a TOML file
whose ``[landcover]`` table maps codes to a class name of ``CostParams().surfaces``
(``smooth_gravel`` … ``sand``), ``"water"`` or ``"impassable"`` (a rigid obstacle)::

    [landcover]
    30 = "dirt"
    80 = "water"
    50 = "impassable"

Two presets ship with offroad: ``"worldcover"`` (ESA WorldCover 10 m class codes) and
``"nlcd"`` (USGS NLCD class codes); :func:`preset_path` gives their files, whose
comments justify every line. A code present in the raster but absent from the table
is an :class:`~offroad.errors.InvalidInputError` listing the codes. Nodata cells of
the land-cover raster, and DEM cells outside its extent, get
``CostParams.default_surface`` (the surface a DEM without land cover has everywhere).

>>> import numpy as np
>>> from offroad import Dem
>>> table = read_table({10: "dirt", 20: "water", 30: "impassable"})
>>> codes = [[10, 20, 30], [10, 10, np.nan]]          # NaN: nodata
>>> surface, obstacles = landcover_layers(Dem(np.zeros((2, 3))), codes, table)
>>> surface.tolist()                                  # nodata: default_surface (3)
[[4, 6, 7], [4, 4, 3]]
>>> obstacles.tolist()
[[False, False, True], [False, False, False]]
"""

from __future__ import annotations

import os
import tomllib
from collections.abc import Mapping
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from offroad import io
from offroad.config import OBSTACLE_CODE, WATER_CODE, CostParams
from offroad.dem import Dem
from offroad.errors import InvalidInputError

if TYPE_CHECKING:
    from importlib.resources.abc import Traversable

    from numpy.typing import ArrayLike

__all__ = ["PRESETS", "landcover_layers", "preset_path", "read_table"]

#: The shipped class tables (package data under ``offroad/landcover_tables/``).
PRESETS: tuple[str, ...] = ("worldcover", "nlcd")

#: A class table: land-cover code → offroad surface code (0-5, 6 water, 7 obstacle).
Table = dict[int, int]


def preset_path(name: str) -> Traversable:
    """The TOML file of a shipped preset (``"worldcover"`` or ``"nlcd"``)."""
    if name not in PRESETS:
        raise InvalidInputError(f"unknown land-cover preset '{name}'; use one of {list(PRESETS)}")
    return resources.files("offroad").joinpath("landcover_tables", f"{name}.toml")


def read_table(
    table: str | os.PathLike[str] | Mapping[int, str], params: CostParams | None = None
) -> Table:
    """A class table as land-cover code → offroad surface code.

    ``table`` is a preset name (:data:`PRESETS`), the path of a TOML file with a
    ``[landcover]`` table, or a mapping code → class name. Class names are those of
    ``params.surfaces`` plus ``"water"`` and ``"impassable"``.

    Raises:
        InvalidInputError: unknown preset, unreadable file, no ``[landcover]`` table,
            a key that is not an integer code, an unknown class name.
    """
    params = CostParams() if params is None else params
    where = "the land-cover table"
    if isinstance(table, Mapping):
        raw: Mapping[Any, Any] = table
    else:
        if isinstance(table, str) and table in PRESETS:
            source = preset_path(table)
            where = f"the '{table}' preset"
            text = source.read_bytes()
        else:
            p = Path(table)
            where = str(p)
            try:
                text = p.read_bytes()
            except OSError as exc:
                raise InvalidInputError(
                    f"{p}: cannot read the land-cover table ({exc.strerror}); "
                    f"give a TOML file or one of the presets {list(PRESETS)}"
                ) from None
        try:
            doc = tomllib.loads(text.decode("utf-8"))
        except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
            raise InvalidInputError(f"{where}: not a valid TOML file ({exc})") from None
        unknown = sorted(set(doc) - {"landcover"})
        if unknown:
            raise InvalidInputError(f"{where}: unknown key(s) {unknown}; expected [landcover]")
        section = doc.get("landcover")
        if not isinstance(section, dict):
            raise InvalidInputError(
                f'{where}: no [landcover] table (code = "class name", e.g. 30 = "dirt")'
            )
        raw = section
    names = {s.name: s.code for s in params.surfaces}
    names["water"] = WATER_CODE
    names["impassable"] = OBSTACLE_CODE
    out: Table = {}
    for key, value in raw.items():
        try:
            code = int(str(key).strip())
        except ValueError:
            raise InvalidInputError(
                f"{where}: the key '{key}' is not an integer land-cover code"
            ) from None
        if not isinstance(value, str) or value not in names:
            raise InvalidInputError(
                f"{where}: code {code} maps to {value!r}, not one of {sorted(names)}"
            )
        out[code] = names[value]
    if not out:
        raise InvalidInputError(f"{where}: the [landcover] table is empty")
    return out


def landcover_layers(
    dem: Dem,
    landcover: str | os.PathLike[str] | ArrayLike,
    table: str | os.PathLike[str] | Mapping[int, str] | Table,
    params: CostParams | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """The ``surface`` (uint8 codes) and ``obstacles`` (bool) arrays of a land-cover
    raster on ``dem``'s grid.

    ``landcover`` is a raster file in any CRS and resolution, reprojected onto the
    DEM grid with nearest-neighbour resampling (:func:`offroad.io.reproject_to_dem`),
    or an array of ``dem.shape`` already on the grid (NaN = nodata). ``table`` is as
    for :func:`read_table` (or its result). Cells mapped to ``"impassable"`` are
    obstacles (surface code 7); nodata and uncovered cells get
    ``params.default_surface``.

    Raises:
        InvalidInputError: the file cannot be read or reprojected, the array has
            another shape or non-integer codes, a code present is not in the table
            (the message lists them).
    """
    params = CostParams() if params is None else params
    if isinstance(table, Mapping) and all(isinstance(v, int) for v in table.values()):
        codes_of: Mapping[int, int] = {int(k): int(v) for k, v in table.items()}
    else:
        codes_of = read_table(table, params)  # type: ignore[arg-type]
    if isinstance(landcover, str | os.PathLike):
        values, valid = io.reproject_to_dem(landcover, dem, "land-cover")
        what = str(landcover)
    else:
        a = np.asarray(landcover)
        if a.shape != dem.shape:
            raise InvalidInputError(f"landcover has shape {a.shape} but the DEM has {dem.shape}")
        if not np.issubdtype(a.dtype, np.number) or np.issubdtype(a.dtype, np.complexfloating):
            raise InvalidInputError(f"landcover must hold integer class codes, got {a.dtype}")
        valid = np.isfinite(a) if np.issubdtype(a.dtype, np.floating) else np.ones(a.shape, bool)
        if np.any(a[valid] != np.round(a[valid])):
            raise InvalidInputError("landcover must hold integer class codes")
        values = np.where(valid, a, 0).astype(np.int64)
        what = "landcover"
    present = np.unique(values[valid])
    missing = [int(c) for c in present if int(c) not in codes_of]
    if missing:
        raise InvalidInputError(
            f"{what}: land-cover code(s) {missing} are not in the class table "
            f"(it maps {sorted(codes_of)}); add them to a copy of the table"
        )
    surface = np.full(dem.shape, params.default_surface, dtype=np.uint8)
    for code in present:
        surface[valid & (values == code)] = codes_of[int(code)]
    return surface, surface == OBSTACLE_CODE

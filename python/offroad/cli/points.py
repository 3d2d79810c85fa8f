"""The start, goal and via points of `offroad plan`: the three coordinate forms
(`row,col`, `x,y` in the DEM's CRS, `lon,lat`), parsed in order, and resolved to cells
with messages that name the point and the map's bounds in the form given."""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, TypeVar

from offroad import io
from offroad.cli._common import UsageError
from offroad.dem import Dem
from offroad.errors import InvalidInputError

__all__ = ["FORMS", "AppendPoint", "PointArg", "PointError", "point_args", "resolve_point"]

_Number = TypeVar("_Number", int, float)

#: The point options: option suffix → (what the value is, its parser kind).
FORMS = {"": "row,col", "-xy": "x,y", "-lonlat": "lon,lat"}


class PointError(ValueError):
    """A start/goal/via option that does not parse."""


@dataclass(frozen=True)
class PointArg:
    """One point option as given: ``option`` (``--via-xy``), its ``text`` and the
    point's ``label`` (``start``, ``goal``, ``via point 2``)."""

    option: str
    text: str
    label: str


class AppendPoint(argparse.Action):
    """Collects --via, --via-xy and --via-lonlat in command-line order."""

    def __call__(
        self,
        parser: argparse.ArgumentParser,
        namespace: argparse.Namespace,
        values: str | Sequence[Any] | None,
        option_string: str | None = None,
    ) -> None:
        points = list(getattr(namespace, self.dest, None) or [])
        points.append((option_string, values))
        setattr(namespace, self.dest, points)


def _pair(text: str, what: str, kind: Callable[[str], _Number]) -> tuple[_Number, _Number]:
    parts = text.replace(" ", "").split(",")
    if len(parts) != 2:
        raise PointError(f"{what} must be two numbers separated by a comma, got '{text}'")
    try:
        a, b = kind(parts[0]), kind(parts[1])
    except ValueError:
        raise PointError(
            f"{what} must be two {'integers' if kind is int else 'numbers'}, got '{text}'"
        ) from None
    if not (math.isfinite(a) and math.isfinite(b)):
        raise PointError(f"{what} must be two finite numbers, got '{text}'")
    return a, b


def _g(v: float) -> str:
    return f"{v:.10g}"


def _bounds_text(dem: Dem, form: str) -> str:
    rows, cols = dem.shape
    if form == "":
        return f"rows 0..{rows - 1}, cols 0..{cols - 1}"
    if form == "-xy":
        left, bottom, right, top = dem.bounds
        where = f" ({dem.crs})" if dem.crs else ""
        return f"x {_g(left)}..{_g(right)}, y {_g(bottom)}..{_g(top)}{where}"
    west, south, east, north = io.lonlat_bounds(dem)
    return f"lon {_g(west)}..{_g(east)}, lat {_g(south)}..{_g(north)}"


def _lonlat_inside(dem: Dem, lon: float, lat: float) -> bool:
    try:
        return bool(dem.contains_xy(io.lonlat_to_xy(dem, lon, lat)))
    except InvalidInputError:
        return False


def _swap_hint(dem: Dem, option: str, form: str, a: float, b: float) -> str:
    """A hint when the values swapped (lon/lat) would fall on the map."""
    if form == "-lonlat" and _lonlat_inside(dem, b, a):
        return f"; did you mean {option} {_g(b)},{_g(a)} (longitude first)?"
    if form == "-xy" and io.is_geographic(dem) and bool(dem.contains_xy((b, a))):
        return f"; did you mean {option} {_g(b)},{_g(a)} (x is the longitude)?"
    if form == "-xy" and dem.crs is not None and not io.is_geographic(dem):
        base = option[: -len("-xy")]
        for lon, lat in ((a, b), (b, a)):
            if _lonlat_inside(dem, lon, lat):
                return f"; did you mean {base}-lonlat {_g(lon)},{_g(lat)}?"
    return ""


def resolve_point(dem: Dem, point: PointArg) -> tuple[int, int]:
    """The (row, col) of one point option.

    Raises:
        UsageError: the value does not parse, needs a CRS the DEM lacks, or lies
            outside the map (one line: the option, the point and the map's bounds
            in the form given, and a hint when swapped lon/lat would fit).
    """
    form = next(f for f in ("-lonlat", "-xy", "") if point.option.endswith(f))
    given = f"{point.option} {point.text}"
    try:
        if form == "":
            r, c = _pair(point.text, point.option, int)
            rows, cols = dem.shape
            if not (0 <= r < rows and 0 <= c < cols):
                raise UsageError(
                    f"{point.label} {given} is outside the map: {_bounds_text(dem, form)}"
                )
            return r, c
        a, b = _pair(point.text, point.option, float)
    except PointError as e:
        raise UsageError(str(e)) from None
    if form == "-lonlat":
        if dem.crs is None:
            raise UsageError(f"{point.option} needs a georeferenced DEM (this one has no CRS)")
        inside = _lonlat_inside(dem, a, b)
        xy = io.lonlat_to_xy(dem, a, b) if inside else (math.nan, math.nan)
    else:
        xy = (a, b)
    if not bool(dem.contains_xy(xy)):
        raise UsageError(
            f"{point.label} {given} is outside the map: {_bounds_text(dem, form)}"
            + _swap_hint(dem, point.option, form, a, b)
        )
    cell = dem.xy_to_cell([xy])[0]
    return int(cell[0]), int(cell[1])


def point_args(args: argparse.Namespace) -> list[PointArg]:
    """The start, the via points in order and the goal, as given."""

    def one(which: str) -> PointArg:
        given = [
            (f"--{which}{form}", getattr(args, f"{which}{form.replace('-', '_')}"))
            for form in FORMS
            if getattr(args, f"{which}{form.replace('-', '_')}")
        ]
        if len(given) != 1:
            raise UsageError(f"give exactly one of --{which}, --{which}-xy, --{which}-lonlat")
        return PointArg(given[0][0], given[0][1], which)

    vias = [
        PointArg(option, text, f"via point {i}")
        for i, (option, text) in enumerate(getattr(args, "via", None) or [], start=1)
    ]
    return [one("start"), *vias, one("goal")]

"""Route outputs other tools can load: GeoJSON (QGIS, geopandas), CSV (a vehicle's
path follower) and the versioned JSON document of `offroad plan --json`
(schema: `offroad/schemas/plan.schema.json`)."""

from __future__ import annotations

import csv
import io
import json
import math
from importlib import resources
from typing import TYPE_CHECKING, Any

import numpy as np

from offroad.route import waypoint_name

if TYPE_CHECKING:
    from offroad.metrics import PathMetrics
    from offroad.planning import PlanResult
    from offroad.smoothing import SmoothedPath
    from offroad.terrain import Terrain

#: Version of the JSON documents (`plan` and `paper --json`); bumped on any change
#: that could break a reader.
SCHEMA_VERSION = "2.2"


def schema(name: str) -> dict[str, Any]:
    """The JSON Schema `name` ("plan" or "paper") shipped in the package."""
    text = (
        resources.files("offroad")
        .joinpath("schemas", f"{name}.schema.json")
        .read_text(encoding="utf-8")
    )
    return json.loads(text)


def strict(value: Any) -> Any:
    """``value`` with every non-finite float (NaN, ±inf) replaced by ``None`` and numpy
    scalars and arrays turned into plain Python, so that it encodes as strict JSON.

    >>> strict({"k": [1.0, float("inf")], "n": np.float64("nan"), "a": np.arange(2)})
    {'k': [1.0, None], 'n': None, 'a': [0, 1]}
    """
    if isinstance(value, dict):
        return {str(k): strict(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [strict(v) for v in value]
    if isinstance(value, np.ndarray):
        return strict(value.tolist())
    if isinstance(value, bool | np.bool_):
        return bool(value)
    if isinstance(value, int | np.integer):
        return int(value)
    if isinstance(value, float | np.floating):
        v = float(value)
        return v if math.isfinite(v) else None
    return value


def dumps(doc: Any, **kwargs: Any) -> str:
    """``doc`` as strict JSON (RFC 8259): ``allow_nan=False``, non-finite numbers as
    ``null`` (:func:`strict`), so JavaScript's ``JSON.parse`` reads every document
    offroad writes.

    >>> dumps({"curvature": [0.5, float("inf")]})
    '{"curvature": [0.5, null]}'
    """
    return json.dumps(strict(doc), allow_nan=False, **kwargs)


def _grid_xyz(terrain: Terrain, result: PlanResult) -> np.ndarray:
    z = terrain.elevation[result.cells[:, 0], result.cells[:, 1]]
    return np.column_stack([result.xy, z])


def _crs_member(crs: str | None) -> dict[str, Any] | None:
    if not crs:
        return None
    return {"type": "name", "properties": {"name": crs}}


def _finite(v: float) -> float | None:
    return float(v) if np.isfinite(v) else None


def _spacing(smoothed: SmoothedPath | None) -> float | None:
    """The sample spacing the smoothed route was sampled at (None when not smoothed)."""
    if smoothed is None or smoothed.sample_spacing_m is None:
        return None
    return float(smoothed.sample_spacing_m)


def _legs(result: PlanResult) -> list[dict[str, Any]]:
    """The ``legs`` member: one object per leg of a :class:`~offroad.route.Route`
    (a plain result is one leg), with its ends, effort and metrics."""
    legs = getattr(result, "legs", None) or [result]
    leg_metrics = getattr(result, "leg_metrics", None) or [None] * len(legs)
    out = []
    for leg, m in zip(legs, leg_metrics, strict=True):
        sm = leg.smoothed
        out.append(
            {
                "from": [int(v) for v in leg.cells[0]],
                "to": [int(v) for v in leg.cells[-1]],
                "cells": len(leg.cells),
                "search_nodes": int(leg.search_nodes),
                "length_m": float(leg.length_m),
                "cost_j": float(leg.cost_j),
                "feasible": bool(sm.feasible) if sm is not None else None,
                "metrics": None if m is None else {k: _finite(v) for k, v in m.as_dict().items()},
            }
        )
    return out


def _waypoints(result: PlanResult) -> list[list[int]]:
    w = getattr(result, "waypoints", None)
    if w is None or len(w) == 0:
        w = np.array([result.cells[0], result.cells[-1]])
    return [[int(r), int(c)] for r, c in w]


def route_geojson(
    terrain: Terrain,
    result: PlanResult,
    metrics: PathMetrics,
    smoothed: SmoothedPath | None = None,
    raw_metrics: PathMetrics | None = None,
    *,
    config: dict[str, Any] | None = None,
) -> dict[str, Any]:
    """A FeatureCollection in the DEM's CRS: the route (smoothed when given) as a 3D
    LineString with the metrics, the legs (a :class:`~offroad.route.Route`'s
    per-leg metrics) and the effective ``config`` as properties; the raw grid path;
    and one Point per waypoint (``role`` ``waypoint``, ``name`` start, via point i
    or goal)."""
    features = []
    props: dict[str, Any] = {
        "role": "route",
        "planner": result.planner,
        "smoother": smoothed.smoother if smoothed is not None else None,
        "feasible": bool(smoothed.feasible) if smoothed is not None else None,
        "sample_spacing_m": _spacing(smoothed),
        "search_nodes": int(result.search_nodes),
        **{k: _finite(v) for k, v in metrics.as_dict().items()},
        "waypoints": _waypoints(result),
        "legs": _legs(result),
    }
    if config is not None:
        props["config"] = config
    if smoothed is not None:
        coords = np.column_stack([smoothed.xy, smoothed.z])
    else:
        coords = _grid_xyz(terrain, result)
    features.append(
        {
            "type": "Feature",
            "properties": props,
            "geometry": {"type": "LineString", "coordinates": coords.tolist()},
        }
    )
    raw_props = {"role": "grid_path", "planner": result.planner, "cells": len(result.cells)}
    if raw_metrics is not None:
        raw_props.update({k: _finite(v) for k, v in raw_metrics.as_dict().items()})
    features.append(
        {
            "type": "Feature",
            "properties": raw_props,
            "geometry": {"type": "LineString", "coordinates": _grid_xyz(terrain, result).tolist()},
        }
    )
    cells = np.array(_waypoints(result))
    xyz = np.column_stack(
        [terrain.dem.cell_to_xy(cells), terrain.elevation[cells[:, 0], cells[:, 1]]]
    )
    for i, (cell, p) in enumerate(zip(cells, xyz, strict=True)):
        features.append(
            {
                "type": "Feature",
                "properties": {
                    "role": "waypoint",
                    "name": waypoint_name(i, len(cells)),
                    "index": i,
                    "cell": [int(cell[0]), int(cell[1])],
                },
                "geometry": {"type": "Point", "coordinates": p.tolist()},
            }
        )
    doc: dict[str, Any] = {"type": "FeatureCollection", "features": features}
    crs = _crs_member(terrain.dem.crs)
    if crs is not None:
        doc["crs"] = crs
    return doc


def _num(v: float) -> str:
    """A float as its shortest exact text (``repr``): coordinates keep the full
    precision of their CRS (a degree's 4th decimal is 11 m); NaN as an empty field.

    >>> _num(-97.51234567890123), _num(0.1), _num(float("nan")), _num(float("inf"))
    ('-97.51234567890123', '0.1', '', 'inf')
    """
    f = float(v)
    return "" if math.isnan(f) else repr(f)


def route_csv(smoothed: SmoothedPath) -> str:
    """The smoothed samples as CSV: s, x, y, z, heading, curvature."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["s_m", "x", "y", "z_m", "heading_rad", "curvature_per_m"])
    for s, (x, y), z, h, k in zip(
        smoothed.s, smoothed.xy, smoothed.z, smoothed.heading, smoothed.curvature, strict=True
    ):
        w.writerow([_num(s), _num(x), _num(y), _num(z), _num(h), _num(k)])
    return buf.getvalue()


def grid_csv(terrain: Terrain, result: PlanResult) -> str:
    """The grid path as CSV (when not smoothed): row, col, x, y, z."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["row", "col", "x", "y", "z_m"])
    for (r, c), (x, y, z) in zip(result.cells, _grid_xyz(terrain, result), strict=True):
        w.writerow([int(r), int(c), _num(x), _num(y), _num(z)])
    return buf.getvalue()


def plan_document(
    terrain: Terrain,
    result: PlanResult,
    metrics: PathMetrics,
    smoothed: SmoothedPath | None = None,
    *,
    config: dict[str, Any] | None = None,
) -> dict[str, Any]:
    """The JSON object of `offroad plan --json` (schema `plan`); encode it with
    :func:`dumps` (strict JSON)."""
    doc: dict[str, Any] = {
        "schema": "offroad.plan",
        "schema_version": SCHEMA_VERSION,
        "planner": result.planner,
        "found": True,
        "search_nodes": int(result.search_nodes),
        "forward_nodes": int(result.forward_nodes),
        "backward_nodes": int(result.backward_nodes),
        "lower_bound": None if result.lower_bound is None else _finite(result.lower_bound),
        "gap_bound": None if result.gap_bound is None else _finite(result.gap_bound),
        "times_ms": {k: float(v) for k, v in result.times_ms.items()},
        "metrics": {k: _finite(v) for k, v in metrics.as_dict().items()},
        "feasible": bool(smoothed.feasible) if smoothed is not None else None,
        "violations": [
            {
                "sample": v.sample,
                "kind": v.kind,
                "value": _finite(v.value),
                "limit": _finite(v.limit),
            }
            for v in (smoothed.violations if smoothed is not None else [])
        ],
        "crs": terrain.dem.crs,
        "waypoints": _waypoints(result),
        "legs": _legs(result),
        "path": {
            "cells": result.cells.tolist(),
            "xy": result.xy.tolist(),
        },
    }
    if smoothed is not None:
        doc["path"]["key_cells"] = smoothed.key_cells.tolist()
        doc["path"]["smoothed"] = {
            "smoother": smoothed.smoother,
            "sample_spacing_m": _spacing(smoothed),
            "s": smoothed.s.tolist(),
            "x": smoothed.xy[:, 0].tolist(),
            "y": smoothed.xy[:, 1].tolist(),
            "z": smoothed.z.tolist(),
            "heading": smoothed.heading.tolist(),
            "curvature": smoothed.curvature.tolist(),
        }
    if config is not None:
        doc["config"] = config
    return doc


def failure_document(planner: str, reason: str, error: str) -> dict[str, Any]:
    """The JSON object of `offroad plan --json` when no path was found (schema `plan`)."""
    return {
        "schema": "offroad.plan",
        "schema_version": SCHEMA_VERSION,
        "planner": planner,
        "found": False,
        "reason": reason,
        "error": error,
    }

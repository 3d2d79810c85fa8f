"""Route outputs other tools can load: GeoJSON (QGIS, geopandas), CSV (a vehicle's
path follower) and the versioned JSON document of `offroad plan --json`
(schema: `offroad/schemas/plan.schema.json`)."""

from __future__ import annotations

import csv
import io
import json
from importlib import resources
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from offroad.metrics import PathMetrics
    from offroad.planning import PlanResult
    from offroad.smoothing import SmoothedPath
    from offroad.terrain import Terrain

#: Version of the JSON documents (`plan` and `paper --json`); bumped on any change
#: that could break a reader.
SCHEMA_VERSION = "2.0"


def schema(name: str) -> dict[str, Any]:
    """The JSON Schema `name` ("plan" or "paper") shipped in the package."""
    text = (
        resources.files("offroad")
        .joinpath("schemas", f"{name}.schema.json")
        .read_text(encoding="utf-8")
    )
    return json.loads(text)


def _grid_xyz(terrain: Terrain, result: PlanResult) -> np.ndarray:
    z = terrain.elevation[result.cells[:, 0], result.cells[:, 1]]
    return np.column_stack([result.xy, z])


def _crs_member(crs: str | None) -> dict[str, Any] | None:
    if not crs:
        return None
    return {"type": "name", "properties": {"name": crs}}


def _finite(v: float) -> float | None:
    return float(v) if np.isfinite(v) else None


def route_geojson(
    terrain: Terrain,
    result: PlanResult,
    metrics: PathMetrics,
    smoothed: SmoothedPath | None = None,
    raw_metrics: PathMetrics | None = None,
) -> dict[str, Any]:
    """A FeatureCollection: the route (smoothed when given) as a 3D LineString in the
    DEM's CRS with the metrics as properties, and the raw grid path."""
    features = []
    props = {
        "role": "route",
        "planner": result.planner,
        "smoother": smoothed.smoother if smoothed is not None else None,
        "feasible": bool(smoothed.feasible) if smoothed is not None else None,
        "search_nodes": int(result.search_nodes),
        **{k: _finite(v) for k, v in metrics.as_dict().items()},
    }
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
    doc: dict[str, Any] = {"type": "FeatureCollection", "features": features}
    crs = _crs_member(terrain.dem.crs)
    if crs is not None:
        doc["crs"] = crs
    return doc


def route_csv(smoothed: SmoothedPath) -> str:
    """The smoothed samples as CSV: s, x, y, z, heading, curvature."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["s_m", "x", "y", "z_m", "heading_rad", "curvature_per_m"])
    for s, (x, y), z, h, k in zip(
        smoothed.s, smoothed.xy, smoothed.z, smoothed.heading, smoothed.curvature, strict=True
    ):
        w.writerow([f"{s:.4f}", f"{x:.4f}", f"{y:.4f}", f"{z:.4f}", f"{h:.6f}", f"{k:.6f}"])
    return buf.getvalue()


def grid_csv(terrain: Terrain, result: PlanResult) -> str:
    """The grid path as CSV (when not smoothed): row, col, x, y, z."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["row", "col", "x", "y", "z_m"])
    for (r, c), (x, y, z) in zip(result.cells, _grid_xyz(terrain, result), strict=True):
        w.writerow([int(r), int(c), f"{x:.4f}", f"{y:.4f}", f"{z:.4f}"])
    return buf.getvalue()


def plan_document(
    terrain: Terrain,
    result: PlanResult,
    metrics: PathMetrics,
    smoothed: SmoothedPath | None = None,
) -> dict[str, Any]:
    """The JSON object of `offroad plan --json` (schema `plan`)."""
    doc: dict[str, Any] = {
        "schema": "offroad.plan",
        "schema_version": SCHEMA_VERSION,
        "planner": result.planner,
        "found": True,
        "search_nodes": int(result.search_nodes),
        "forward_nodes": int(result.forward_nodes),
        "backward_nodes": int(result.backward_nodes),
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
        "path": {
            "cells": result.cells.tolist(),
            "xy": result.xy.tolist(),
        },
    }
    if smoothed is not None:
        doc["path"]["key_cells"] = smoothed.key_cells.tolist()
        doc["path"]["smoothed"] = {
            "smoother": smoothed.smoother,
            "s": smoothed.s.tolist(),
            "x": smoothed.xy[:, 0].tolist(),
            "y": smoothed.xy[:, 1].tolist(),
            "z": smoothed.z.tolist(),
            "heading": smoothed.heading.tolist(),
            "curvature": smoothed.curvature.tolist(),
        }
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

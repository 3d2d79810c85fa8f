"""`offroad plan` on maps larger than memory: a layers file of `offroad layers --tiled`
is planned tile by tile (`offroad.tiled.plan`), and a DEM whose in-memory path would
need more than ``--memory-gb`` gets its layers built tile by tile first, both said so
on stderr. A DEM too large for this machine's memory without ``--memory-gb`` is a
usage error pointing to the tiled path, never a MemoryError or an OOM kill.

The tiled route is the grid path (no smoothing: that needs the in-memory terrain);
``--out`` writes it as a GeoJSON LineString in the file's CRS with its metrics,
``--csv`` its cells and coordinates, ``--json`` one strict JSON object.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import tempfile
from pathlib import Path
from typing import Any

from offroad import _atomic, _core, io, routes
from offroad.cli._common import EXIT_OK, UsageError
from offroad.cli.points import point_args, resolve_point
from offroad.config import Vehicle
from offroad.dem import Dem
from offroad.planning import PlanResult

__all__ = ["add_options", "plan_if_tiled"]

#: Bytes per cell of the in-memory path: the layers and `optimal`'s search nodes.
SEARCH_BYTES_PER_CELL = 50


def add_options(p: argparse.ArgumentParser) -> None:
    """The 'maps larger than memory' option group of `offroad plan`."""
    g = p.add_argument_group("maps larger than memory (offroad[dask]: docs/tiled.md)")
    g.add_argument(
        "--memory-gb",
        type=float,
        default=None,
        metavar="GB",
        help="plan within about this much memory: a DEM whose in-memory path needs more is "
        "planned tile by tile (its layers built first, said on stderr); a layers file of "
        "'offroad layers --tiled' always is (default budget 2)",
    )
    g.add_argument(
        "--tiled-mode",
        choices=("corridor", "exact"),
        default=None,
        help="tile-by-tile planner: corridor (coarse to fine, the default) or exact "
        "(the optimum of the whole map); --planner optimal or --planner bounded means exact",
    )


def _machine_bytes() -> int | None:
    try:
        return int(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))
    except (ValueError, OSError, AttributeError):
        return None


def _frame(path: Path) -> Dem:
    """The grid of a layers file as a `Dem` frame (coordinates only)."""
    from offroad.tiled.layerfile import LayerFile

    with LayerFile(path) as lf:
        a, _, c, _, e, f = lf.transform
        return Dem.frame(lf.shape, lf.cell_size_m, (c, f), lf.crs, crs_cell_size=(a, -e))


def _need_bytes(shape: tuple[int, int]) -> int:
    rows, cols = shape
    return int(_core.terrain_bytes_estimate(rows, cols)) + rows * cols * SEARCH_BYTES_PER_CELL


def plan_if_tiled(
    args: argparse.Namespace, vehicle: Vehicle, planner: str, options: dict[str, Any]
) -> int | None:
    """Runs the tiled path when it applies (a layers file, or a DEM over the budget) and
    returns the exit status; None when the in-memory path should run."""
    dem = getattr(args, "dem", None)
    if dem is None or getattr(args, "scenario", None):
        return None
    info = io.raster_grid(dem)
    if info is None:
        return None
    shape, is_layers = info
    budget = args.memory_gb
    if budget is not None and not (math.isfinite(budget) and budget > 0):
        raise UsageError(f"--memory-gb must be a number > 0, got {budget:g}")
    need = _need_bytes(shape)
    if not is_layers:
        if budget is None:
            have = _machine_bytes()
            if have is None or need <= 0.8 * have:
                return None
            raise UsageError(
                f"{dem}: a {shape[0]} x {shape[1]} DEM needs about {need / 2**30:.1f} GB in memory, "
                f"this machine has {have / 2**30:.1f} GB: plan it tile by tile with --memory-gb, or "
                f"'offroad layers {dem} --tiled --out layers.tif' then 'offroad plan layers.tif'"
            )
        if need <= budget * 2**30:
            return None
    _tiled_available()
    # The default planner on a tiled map is the corridor planner; a named exact or
    # bounded planner asks for the tiled exact search (which proves its optimum).
    named = getattr(args, "planner", None) is not None
    exact = planner == "optimal" or (planner == "bounded" and named)
    mode = args.tiled_mode or ("exact" if exact else "corridor")
    gb = 2.0 if budget is None else budget
    with tempfile.TemporaryDirectory(prefix="offroad-layers-") as work:
        layers = Path(dem)
        if not is_layers:
            from offroad.tiled import build_layers

            layers = Path(work) / "layers.tif"
            print(
                f"{dem}: the in-memory path needs about {need / 2**30:.1f} GB, over --memory-gb "
                f"{gb:g}: building its layers tile by tile in {layers}, then planning tile by tile "
                f"({mode})",
                file=sys.stderr,
            )
            build_layers(dem, layers, tile_px=1024, progress=sys.stderr.isatty() and not args.json)
        else:
            print(
                f"{dem}: a tiled layers file: planning tile by tile ({mode}, --memory-gb {gb:g})",
                file=sys.stderr,
            )
        return _run(args, layers, mode, gb, vehicle, options)


def _tiled_available() -> None:
    try:
        import offroad.tiled  # noqa: F401
    except ImportError as exc:
        raise UsageError(str(exc)) from None


def _run(
    args: argparse.Namespace,
    layers: Path,
    mode: str,
    gb: float,
    vehicle: Vehicle,
    options: dict[str, Any],
) -> int:
    from offroad.tiled import plan

    if getattr(args, "reproject", None) is not None:
        raise UsageError(
            "--reproject is for a DEM; a tiled layers file keeps the grid it was built on"
        )
    frame = _frame(layers)
    points = point_args(args)
    if len(points) != 2:
        raise UsageError("via points are not supported tile by tile yet: plan each leg on its own")
    start, goal = (resolve_point(frame, p) for p in points)
    if getattr(args, "smooth", None):
        raise UsageError("--smooth needs the in-memory terrain: a tiled route is the grid path")
    if getattr(args, "plot", None):
        raise UsageError(
            "--plot needs the in-memory terrain; open the --out GeoJSON in QGIS instead"
        )
    keep = {k: v for k, v in options.items() if k not in ("suboptimality", "parallel")}
    result = plan(
        layers,
        start,
        goal,
        mode="exact" if mode == "exact" else "corridor",
        memory_gb=gb,
        vehicle=vehicle,
        progress=False if args.json else None,
        **keep,
    )
    doc = _document(result, frame, mode)
    if args.out:
        _atomic.write_text(args.out, routes.dumps(_geojson(result, frame, doc)))
    if args.csv:
        lines = ["row,col,x,y"] + [
            f"{int(r)},{int(c)},{float(x)!r},{float(y)!r}"
            for (r, c), (x, y) in zip(result.cells, result.xy, strict=True)
        ]
        _atomic.write_text(args.csv, "\n".join(lines) + "\n")
    if args.json:
        print(routes.dumps(doc))
    else:
        print(
            f"{result.planner}: {len(result.cells)} cells, {result.search_nodes} cells settled, "
            f"{result.search_time_ms / 1e3:.1f} s"
        )
        gap = "-" if result.gap_bound is None else f"{100 * result.gap_bound:.2f} %"
        print(
            f"  length {result.length_m:.2f} m, J {result.cost_j:.1f}, "
            f"lower bound {result.lower_bound:.1f} (gap <= {gap})"
        )
        for path in (args.out, args.csv):
            if path:
                print(f"wrote {path}")
    return EXIT_OK


def _document(result: PlanResult, frame: Dem, mode: str) -> dict[str, Any]:
    return {
        "planner": result.planner,
        "mode": mode,
        "crs": frame.crs,
        "cost_j": result.cost_j,
        "terrain_cost": result.terrain_cost,
        "risk": result.risk,
        "search_cost": result.search_cost,
        "lower_bound": result.lower_bound,
        "gap_bound": result.gap_bound,
        "length_m": result.length_m,
        "search_nodes": result.search_nodes,
        "search_time_ms": result.search_time_ms,
        "cells": result.cells.tolist(),
        "xy": result.xy.tolist(),
    }


def _geojson(result: PlanResult, frame: Dem, doc: dict[str, Any]) -> dict[str, Any]:
    props = {k: v for k, v in doc.items() if k not in ("cells", "xy", "crs")}
    out: dict[str, Any] = {
        "type": "FeatureCollection",
        "features": [
            {
                "type": "Feature",
                "geometry": {"type": "LineString", "coordinates": result.xy.tolist()},
                "properties": {"kind": "grid_path", **props},
            }
        ],
    }
    if frame.crs:
        out["crs"] = {"type": "name", "properties": {"name": frame.crs}}
    return out

"""`offroad cost-surface`: the accumulated cost from one or more sources over a DEM,
written as GeoTIFFs with the DEM's georeferencing (what GRASS `r.cost` and Whitebox
`CostDistance` write, on offroad's terrain model and vehicle).

Outputs: ``--out`` the cost (float64, nodata -1 where unreachable or beyond
``--max-cost``), ``--direction`` the step toward the source (uint8 codes of
`offroad.surface.STEPS_8` / `STEPS_24`, nodata 255), ``--allocation`` which source
(int32 in the order of the ``--from`` options, nodata -1), ``--corridor`` the cells on
some path to ``--corridor-to`` within ``--tolerance`` of the optimum (uint8 0/1).
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

import numpy as np

from offroad import io
from offroad.cli._common import (
    EXIT_OK,
    UsageError,
    add_dem_arguments,
    add_terrain_options,
    add_vehicle_options,
    config_from_args,
    terrain_from_args,
    vehicle_from_args,
)
from offroad.cli.points import FORMS, AppendPoint, PointArg, resolve_point
from offroad.planning import options_from
from offroad.surface import NO_DIRECTION, NO_SOURCE, corridor, cost_surface

__all__ = ["POINT_OPTIONS", "add_parser", "cmd_cost_surface"]

#: The point options of the command (each in the three forms of `offroad plan`).
POINT_OPTIONS = ("from", "to", "corridor-to")

#: The nodata value of the written cost raster (costs are never negative).
COST_NODATA = -1.0


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Registers `offroad cost-surface` (func=cmd_cost_surface) on `sub`."""
    p = sub.add_parser(
        "cost-surface",
        help="accumulated cost from sources over a DEM: cost, direction, allocation and "
        "corridor GeoTIFFs",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="examples:\n"
        "  offroad cost-surface dem.tif --from 10,12 --out cost.tif --direction dir.tif\n"
        "  offroad cost-surface dem.tif --from-xy 500120,4100250 --from 300,90 --out cost.tif "
        "--allocation alloc.tif\n"
        "  offroad cost-surface dem.tif --from 10,12 --corridor-to 400,380 --tolerance 0.05 "
        "--corridor corridor.tif\n"
        "\n"
        "direction codes (the step toward the source): 0 N, 1 NE, 2 E, 3 SE, 4 S, 5 SW, 6 W,\n"
        "7 NW, then (24 moves) the 5x5 ring clockwise from (-2, 0); 255 at sources and\n"
        "unreached cells. exit status: 0 written, 1 no path to --corridor-to, 2 bad input",
    )
    add_dem_arguments(p)
    pts = p.add_argument_group(
        "sources and targets (each option in three forms: row,col / -xy x,y / -lonlat lon,lat)"
    )
    helps = {
        "from": "a source (repeatable): the cost is from the nearest source",
        "to": "a target (repeatable): stop once every target is reached (and print its cost)",
        "corridor-to": "the other end of the corridor (with one --from)",
    }
    for which in POINT_OPTIONS:
        for form, what in FORMS.items():
            pts.add_argument(
                f"--{which}{form}",
                dest=which.replace("-", "_"),
                action=AppendPoint,
                metavar=what.upper(),
                help=f"{helps[which]}, as {what}" if form == "" else f"as --{which}, as {what}",
            )
    g = p.add_argument_group("search")
    g.add_argument(
        "--max-cost",
        type=float,
        default=None,
        metavar="J",
        help="leave cells costing more than J unreached (nodata)",
    )
    g.add_argument(
        "--backward",
        action="store_true",
        help="the cost of driving from each cell to the nearest source instead of from it "
        "(differs where slopes and heading limits make costs one-way)",
    )
    g.add_argument(
        "--tolerance",
        type=float,
        default=0.05,
        help="corridor: cells on some path with J <= (1 + this) x optimum (default 0.05)",
    )
    g.add_argument("--risk-weight", type=float, default=None, help="weight of the risk term in J")
    g.add_argument(
        "--inflate-by-vehicle",
        action="store_true",
        default=None,
        help="keep the vehicle's footprint off impassable cells (as offroad plan)",
    )
    add_vehicle_options(
        p.add_argument_group("vehicle (heading limits and footprint, as offroad plan)")
    )
    o = p.add_argument_group("outputs (GeoTIFFs with the DEM's CRS and transform)")
    o.add_argument("--out", type=Path, help="accumulated cost, float64, nodata -1")
    o.add_argument("--direction", type=Path, help="step toward the source, uint8 codes, nodata 255")
    o.add_argument(
        "--allocation", type=Path, help="which source (0, 1, ... as given), int32, nodata -1"
    )
    o.add_argument("--corridor", type=Path, help="corridor cells, uint8 0/1 (needs --corridor-to)")
    add_terrain_options(p)
    p.set_defaults(func=cmd_cost_surface)


def _points(args: argparse.Namespace, which: str, label: str) -> list[PointArg]:
    given = getattr(args, which.replace("-", "_"), None) or []
    return [PointArg(option, text, f"{label} {i}") for i, (option, text) in enumerate(given)]


def _options(args: argparse.Namespace) -> dict[str, Any]:
    config = config_from_args(args)
    options = {
        k: v for k, v in (config.plan if config is not None else {}).items() if k != "planner"
    }
    if args.risk_weight is not None:
        options["risk_weight"] = args.risk_weight
    if args.inflate_by_vehicle:
        options["inflate_by_vehicle"] = True
    return options


def cmd_cost_surface(args: argparse.Namespace) -> int:
    """Runs `offroad cost-surface`."""
    if not args.__dict__.get("from"):
        raise UsageError("give at least one source: --from, --from-xy or --from-lonlat")
    outputs = [args.out, args.direction, args.allocation, args.corridor]
    if not any(outputs):
        raise UsageError("nothing to write: give --out, --direction, --allocation or --corridor")
    ends = _points(args, "corridor-to", "corridor end")
    if (args.corridor is None) != (not ends):
        raise UsageError("--corridor and --corridor-to go together")
    if len(ends) > 1:
        raise UsageError("give one --corridor-to")
    if ends and len(args.__dict__["from"]) != 1:
        raise UsageError("a corridor joins one --from to the --corridor-to point")
    if args.max_cost is not None and not args.max_cost >= 0:
        raise UsageError(f"--max-cost must be >= 0, got {args.max_cost:g}")
    if not (np.isfinite(args.tolerance) and args.tolerance >= 0):
        raise UsageError(f"--tolerance must be a number >= 0, got {args.tolerance:g}")
    vehicle = vehicle_from_args(args)
    options = _options(args)
    options_from("optimal", vehicle, options)  # validates names and values before any work
    terrain, _ = terrain_from_args(args)
    dem = terrain.dem
    sources = [resolve_point(dem, p) for p in _points(args, "from", "source")]
    targets = [resolve_point(dem, p) for p in _points(args, "to", "target")]
    written: list[Path] = []
    if args.out or args.direction or args.allocation:
        s = cost_surface(
            terrain,
            sources,
            targets=targets or None,
            max_cost=args.max_cost,
            backward=args.backward,
            allocation=args.allocation is not None,
            vehicle=vehicle,
            **options,
        )
        reached = np.isfinite(s.cost)
        steps = ", ".join(f"{k}=({dr},{dc})" for k, (dr, dc) in enumerate(s.steps))
        if args.out:
            cost = np.where(reached, s.cost, COST_NODATA)
            written.append(
                io.write_geotiff(
                    args.out,
                    cost,
                    dem,
                    nodata=COST_NODATA,
                    description="cost_from_sources" if not args.backward else "cost_to_sources",
                )
            )
        if args.direction:
            written.append(
                io.write_geotiff(
                    args.direction,
                    s.direction,
                    dem,
                    nodata=NO_DIRECTION,
                    description="direction_to_source",
                    tags={"direction_steps_row_col": steps},
                )
            )
        if args.allocation and s.source_index is not None:
            written.append(
                io.write_geotiff(
                    args.allocation,
                    s.source_index.astype(np.int32),
                    dem,
                    nodata=NO_SOURCE,
                    description="source_index",
                )
            )
        print(
            f"cost surface: {len(sources)} source(s), {s.settled} cells reached in "
            f"{s.time_ms:.0f} ms; max cost {float(s.cost[reached].max()):.6g}"
        )
        for k, t in enumerate(targets):
            print(f"  target {k} {t}: cost {float(s.cost[t]):.10g}")
    if args.corridor:
        (end,) = [resolve_point(dem, p) for p in ends]
        mask = corridor(terrain, sources[0], end, args.tolerance, vehicle=vehicle, **options)
        written.append(io.write_geotiff(args.corridor, mask, dem, description="corridor"))
        print(f"corridor: {int(mask.sum())} cells within {args.tolerance:g} of the optimum")
    for path in written:
        print(f"wrote {path}")
    return EXIT_OK

"""`offroad plan`: plan a route on a DEM from the shell, write it where other tools read it."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable
from pathlib import Path
from typing import TypeVar

from offroad import _atomic, io, routes
from offroad.cli._common import (
    EXIT_NO_PATH,
    EXIT_OK,
    UsageError,
    add_dem_arguments,
    add_terrain_options,
    terrain_from_args,
)
from offroad.config import Vehicle
from offroad.dem import Dem
from offroad.errors import (
    GoalBlockedError,
    GoalOutsideMapError,
    NoPathError,
    OffroadError,
    PlannerTimeoutError,
    PlanningError,
    StartBlockedError,
    StartOutsideMapError,
)
from offroad.metrics import evaluate
from offroad.planning import options_from, plan
from offroad.plot import write_route_figure

__all__ = ["REASONS", "PointError", "add_parser", "cmd_plan", "resolve_cell"]

_Number = TypeVar("_Number", int, float)

#: The `reason` of the failure document for each planning error.
REASONS: dict[type[OffroadError], str] = {
    StartOutsideMapError: "start_outside",
    GoalOutsideMapError: "goal_outside",
    StartBlockedError: "start_blocked",
    GoalBlockedError: "goal_blocked",
    NoPathError: "no_path",
    PlannerTimeoutError: "timeout",
}


class PointError(ValueError):
    """A start/goal option that does not parse."""


def _pair(text: str, what: str, kind: Callable[[str], _Number]) -> tuple[_Number, _Number]:
    parts = text.replace(" ", "").split(",")
    if len(parts) != 2:
        raise PointError(f"{what} must be two numbers separated by a comma, got '{text}'")
    try:
        return kind(parts[0]), kind(parts[1])
    except ValueError:
        raise PointError(
            f"{what} must be two {'integers' if kind is int else 'numbers'}, got '{text}'"
        ) from None


def resolve_cell(args: argparse.Namespace, which: str, dem: Dem) -> tuple[int, int]:
    """The (row, col) of --start / --start-xy / --start-lonlat (likewise goal)."""
    given = [
        (k, getattr(args, f"{which}{k}"))
        for k in ("", "_xy", "_lonlat")
        if getattr(args, f"{which}{k}")
    ]
    if len(given) != 1:
        raise UsageError(f"give exactly one of --{which}, --{which}-xy, --{which}-lonlat")
    kind, text = given[0]
    try:
        if kind == "":
            return _pair(text, f"--{which}", int)
        if kind == "_xy":
            x, y = _pair(text, f"--{which}-xy", float)
        else:
            lon, lat = _pair(text, f"--{which}-lonlat", float)
            x, y = io.lonlat_to_xy(dem, lon, lat)
    except PointError as e:
        raise UsageError(str(e)) from None
    cell = dem.xy_to_cell([[x, y]], clip=False)[0]
    return int(cell[0]), int(cell[1])


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Registers `offroad plan` (func=cmd_plan) on the subcommand parsers `sub`."""
    p = sub.add_parser(
        "plan",
        help="plan a route on a DEM (or a built-in scenario) and write GeoJSON / CSV / PNG / JSON",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="examples:\n"
        "  offroad plan dem.tif --start 10,12 --goal 400,380 --out route.geojson --plot route.png\n"
        "  offroad plan dem.tif --start-lonlat -97.51,33.21 --goal-lonlat -97.49,33.19 --csv route.csv\n"
        "  offroad plan --scenario paper-200 --start 5,5 --goal 195,195 --planner optimal --json",
    )
    add_dem_arguments(p)
    pts = p.add_argument_group("start and goal (one form each)")
    for which in ("start", "goal"):
        pts.add_argument(f"--{which}", help=f"{which} cell as row,col")
        pts.add_argument(f"--{which}-xy", help=f"{which} as x,y in the DEM's CRS")
        pts.add_argument(
            f"--{which}-lonlat", help=f"{which} as lon,lat (WGS84) for a georeferenced DEM"
        )
    g = p.add_argument_group("planner")
    g.add_argument(
        "--planner",
        default="ta-bvns",
        help="astar-2d, astar-3d, ta-astar, ta-bvns (default), optimal",
    )
    g.add_argument(
        "--smooth",
        action=argparse.BooleanOptionalAction,
        default=True,
        help="filter and smooth (default on)",
    )
    g.add_argument(
        "--smoother",
        default="bezier",
        help="bezier (the paper's, default) or g2 (curvature-continuous)",
    )
    g.add_argument(
        "--risk-weight", type=float, default=0.0, help="weight of the risk term in J (default 0)"
    )
    g.add_argument("--max-time-ms", type=float, default=None, help="search time limit, ms")
    g.add_argument("--max-expansions", type=int, default=None, help="search expansion limit")
    v = p.add_argument_group("vehicle")
    v.add_argument(
        "--vehicle-width-m", type=float, default=None, help="track width (default 2.0 m)"
    )
    v.add_argument("--wheelbase-m", type=float, default=None, help="wheelbase (default 2.8 m)")
    v.add_argument(
        "--max-steering-deg",
        type=float,
        default=None,
        help="max front-wheel steering angle (default 35)",
    )
    v.add_argument(
        "--max-curvature", type=float, default=None, help="curvature limit 1/m (default 0.15)"
    )
    o = p.add_argument_group("outputs")
    o.add_argument(
        "--out",
        type=Path,
        help="GeoJSON FeatureCollection: the route (3D LineString) and the grid path",
    )
    o.add_argument(
        "--csv", type=Path, help="CSV of the smoothed samples: s, x, y, z, heading, curvature"
    )
    o.add_argument(
        "--plot", type=Path, help="PNG of the route over the hillshaded map with the searched cells"
    )
    o.add_argument(
        "--json",
        action="store_true",
        help="print one JSON object on stdout (schema plan.schema.json)",
    )
    add_terrain_options(p)
    p.set_defaults(func=cmd_plan)


def _vehicle(args: argparse.Namespace) -> Vehicle:
    kw = {
        "width_m": args.vehicle_width_m,
        "wheelbase_m": args.wheelbase_m,
        "max_steering_deg": args.max_steering_deg,
        "max_curvature_per_m": args.max_curvature,
    }
    return Vehicle(**{k: v for k, v in kw.items() if v is not None})


def cmd_plan(args: argparse.Namespace) -> int:
    """Runs `offroad plan`."""
    vehicle = _vehicle(args)
    terrain, scenario = terrain_from_args(args)
    if scenario is not None:
        args.start = args.start or (
            None if (args.start_xy or args.start_lonlat) else ",".join(map(str, scenario.start))
        )
        args.goal = args.goal or (
            None if (args.goal_xy or args.goal_lonlat) else ",".join(map(str, scenario.goal))
        )
    start = resolve_cell(args, "start", terrain.dem)
    goal = resolve_cell(args, "goal", terrain.dem)
    options = {
        "risk_weight": args.risk_weight,
        "max_time_ms": args.max_time_ms,
        "max_expansions": args.max_expansions,
    }
    options_from(args.planner, vehicle, options)  # validates names and values before any work
    try:
        result = plan(
            terrain,
            start,
            goal,
            planner=args.planner,
            vehicle=vehicle,
            smooth=args.smooth,
            smoother=args.smoother,
            **options,
        )
    except PlanningError as e:
        reason = next((r for cls, r in REASONS.items() if isinstance(e, cls)), "no_path")
        if args.json:
            print(json.dumps(routes.failure_document(args.planner, reason, str(e))))
        print(f"no path ({reason}): {e}", file=sys.stderr)
        return EXIT_NO_PATH
    smoothed = result.smoothed
    raw_metrics = evaluate(terrain, result, vehicle=vehicle, risk_weight=args.risk_weight)
    metrics = (
        evaluate(terrain, smoothed, vehicle=vehicle, risk_weight=args.risk_weight)
        if smoothed
        else raw_metrics
    )
    if args.out:
        doc = routes.route_geojson(terrain, result, metrics, smoothed, raw_metrics)
        _atomic.write_text(args.out, json.dumps(doc))
    if args.csv:
        text = (
            routes.route_csv(smoothed) if smoothed is not None else routes.grid_csv(terrain, result)
        )
        _atomic.write_text(args.csv, text)
    if args.plot:
        write_route_figure(args.plot, terrain, result, smoothed)
    if args.json:
        print(json.dumps(routes.plan_document(terrain, result, metrics, smoothed)))
    else:
        m = metrics
        print(
            f"{result.planner}: {len(result.cells)} cells, {result.search_nodes} search nodes, "
            f"search {result.search_time_ms:.2f} ms"
        )
        print(
            f"  length {m.length_2d_m:.2f} m (3D {m.length_3d_m:.2f} m), terrain cost {m.terrain_cost:.1f}, "
            f"J {m.cost_j:.1f}, max slope {m.max_slope_percent:.1f} %"
        )
        if smoothed is not None:
            print(
                f"  smoothed ({smoothed.smoother}): {len(smoothed.key_cells)} key cells, max curvature "
                f"{m.max_curvature:.4f} 1/m, max steering {m.max_steering_deg:.1f} deg, "
                f"feasible={smoothed.feasible} ({len(smoothed.violations)} violations)"
            )
        for path in (args.out, args.csv, args.plot):
            if path:
                print(f"wrote {path}")
    return EXIT_OK

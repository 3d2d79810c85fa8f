"""`offroad plan`: plan a route on a DEM from the shell, write it where other tools read it.

A start, goal or via point outside the map is a usage error (exit 2, one line
naming the point and the map's bounds in the form it was given); a point on an
impassable cell or a route that cannot be found exits 1 with the reason; with
``--require-feasible`` a smoothed route that is not feasible exits 3 (after
writing the outputs).
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from offroad import _atomic, routes
from offroad.cli import tiled_plan
from offroad.cli._common import (
    EXIT_INFEASIBLE,
    EXIT_NO_PATH,
    EXIT_OK,
    VEHICLE_OPTIONS,
    UsageError,
    add_dem_arguments,
    add_terrain_options,
    add_vehicle_options,
    config_from_args,
    terrain_from_args,
    vehicle_from_args,
)
from offroad.cli.points import FORMS, AppendPoint, PointArg, PointError, point_args, resolve_point
from offroad.configfile import effective_config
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
from offroad.planning import DEFAULT_PLANNER, options_from
from offroad.plot import write_route_figure
from offroad.route import (
    WaypointBlockedError,
    WaypointOutsideMapError,
    check_waypoints,
    plan_route,
)
from offroad.router import cached_router
from offroad.smoothing import DEFAULT_SMOOTHER

__all__ = [
    "PLAN_OPTIONS",
    "REASONS",
    "VEHICLE_OPTIONS",
    "PointArg",
    "PointError",
    "add_parser",
    "cmd_plan",
    "point_args",
    "resolve_point",
]


#: The `reason` of the failure document for each planning error.
REASONS: dict[type[OffroadError], str] = {
    StartOutsideMapError: "start_outside",
    GoalOutsideMapError: "goal_outside",
    WaypointOutsideMapError: "via_outside",
    StartBlockedError: "start_blocked",
    GoalBlockedError: "goal_blocked",
    WaypointBlockedError: "via_blocked",
    NoPathError: "no_path",
    PlannerTimeoutError: "timeout",
}

#: The search options: option, `PlanOptions` field, type, help.
PLAN_OPTIONS: tuple[tuple[str, str, type, str], ...] = (
    ("--risk-weight", "risk_weight", float, "weight of the risk term in J (default 0)"),
    ("--max-time-ms", "max_time_ms", float, "search time limit per leg, ms (default none)"),
    ("--max-expansions", "max_expansions", int, "search expansion limit per leg (default none)"),
    (
        "--suboptimality",
        "suboptimality",
        float,
        "bounded: proven J <= (1 + this) x optimum (default 0.05)",
    ),
)


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Registers `offroad plan` (func=cmd_plan) on the subcommand parsers `sub`."""
    p = sub.add_parser(
        "plan",
        help="plan a route on a DEM (or a built-in scenario) and write GeoJSON / CSV / PNG / JSON",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="examples:\n"
        "  offroad plan dem.tif --start 10,12 --goal 400,380 --out route.geojson --plot route.png\n"
        "  offroad plan dem.tif --start-lonlat -97.51,33.21 --goal-lonlat -97.49,33.19 --csv route.csv\n"
        "  offroad plan dem.tif --start 10,12 --via-xy 500120,4100250 --via 300,90 --goal 400,380\n"
        "  offroad plan dem.npy --cell-size-m 10 --config vehicle.toml --start 5,5 --goal 90,90\n"
        "  offroad plan --scenario paper-200 --start 5,5 --goal 195,195 --planner optimal --json\n"
        "\n"
        "exit status: 0 route found, 1 no route (blocked point, no path, search limit),\n"
        "2 bad input (a point outside the map among them), 3 --require-feasible and the\n"
        "smoothed route is not feasible",
    )
    add_dem_arguments(p)
    pts = p.add_argument_group(
        "start, goal and via points (one form each for start and goal; --via* repeatable, in order)"
    )
    for which in ("start", "goal"):
        pts.add_argument(f"--{which}", metavar="ROW,COL", help=f"{which} cell as row,col")
        pts.add_argument(f"--{which}-xy", metavar="X,Y", help=f"{which} as x,y in the DEM's CRS")
        pts.add_argument(
            f"--{which}-lonlat",
            metavar="LON,LAT",
            help=f"{which} as lon,lat (WGS84) for a georeferenced DEM",
        )
    for form, what in FORMS.items():
        pts.add_argument(
            f"--via{form}",
            dest="via",
            action=AppendPoint,
            metavar=what.upper(),
            help=f"a waypoint between start and goal as {what}; the route passes through "
            "the via points in the order given",
        )
    g = p.add_argument_group("planner")
    g.add_argument(
        "--planner",
        default=None,
        help="astar-2d, astar-3d, ta-astar, ta-bvns, optimal, "
        "bounded (the default: proven within --suboptimality of the optimum)",
    )
    g.add_argument(
        "--smooth",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="filter and smooth (default on)",
    )
    g.add_argument(
        "--smoother",
        default=None,
        help="g2 (curvature-continuous, default) or bezier (the paper's cubic)",
    )
    g.add_argument(
        "--sample-spacing-m",
        dest="sample_spacing_m",
        metavar="METRES",
        type=float,
        default=None,
        help="largest distance between the smoothed route's samples, m (default: automatic, "
        "a quarter of the smaller cell side; curves get closer samples, at most 2 degrees of "
        "turn apart; the checks hold between samples at any spacing)",
    )
    for option, name, kind, text in PLAN_OPTIONS:
        metavar = option[2:].upper().replace("-", "_")
        g.add_argument(option, dest=name, metavar=metavar, type=kind, default=None, help=text)
    g.add_argument(
        "--router-cache",
        metavar="PATH",
        default=None,
        help="exact optimal queries with landmarks (planner optimal): built and saved at PATH "
        "on the first call, loaded on later calls with the same DEM and options",
    )
    g.add_argument(
        "--inflate-by-vehicle",
        action="store_true",
        default=None,
        help="plan around the vehicle's footprint: cells whose centre is closer than half the "
        "width plus --safety-distance-m to an impassable cell are avoided",
    )
    g.add_argument(
        "--require-feasible",
        action="store_true",
        help="exit 3 when the smoothed route is not feasible (the outputs are still written)",
    )
    add_vehicle_options(p.add_argument_group("vehicle"))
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
    tiled_plan.add_options(p)
    add_terrain_options(p)
    p.set_defaults(func=cmd_plan)


def _sample_spacing(args: argparse.Namespace) -> float | None:
    """``--sample-spacing-m``, checked (a usage error unless a finite number > 0)."""
    value = getattr(args, "sample_spacing_m", None)
    if value is not None and not (math.isfinite(value) and value > 0):
        raise UsageError(f"--sample-spacing-m must be a number of metres > 0, got {value:g}")
    return value


def _point_names(points: Sequence[PointArg], cells: Sequence[tuple[int, int]]) -> list[str]:
    """How the messages name each point: ``start (r, c)`` as given in rows and columns,
    ``start (r, c) at --start-lonlat LON,LAT`` for the other forms."""
    names = []
    for point, (r, c) in zip(points, cells, strict=True):
        name = f"{point.label} ({r}, {c})"
        if point.option.endswith(("-xy", "-lonlat")):
            name += f" at {point.option} {point.text}"
        names.append(name)
    return names


def _plan_settings(args: argparse.Namespace) -> tuple[str, dict[str, Any], bool, str]:
    """planner, PlanOptions overrides, smooth and smoother: the options over ``--config``."""
    config = config_from_args(args)
    options = dict(config.plan) if config is not None else {}
    planner = args.planner or options.pop("planner", None) or DEFAULT_PLANNER
    options.pop("planner", None)
    for _, name, _, _ in PLAN_OPTIONS:
        if getattr(args, name) is not None:
            options[name] = getattr(args, name)
    if args.inflate_by_vehicle:
        options["inflate_by_vehicle"] = True
    smooth = args.smooth
    if smooth is None:
        smooth = config.smooth if config is not None and config.smooth is not None else True
    smoother = (
        args.smoother or (config.smoother if config is not None else None) or DEFAULT_SMOOTHER
    )
    return planner, options, bool(smooth), smoother


def _infeasible_line(smoothed: Any, legs: Sequence[Any]) -> str:
    kinds: dict[str, int] = {}
    for v in smoothed.violations:
        kinds[v.kind] = kinds.get(v.kind, 0) + 1
    what = ", ".join(f"{n} {k}" for k, n in kinds.items())
    joints, at = set(), 0  # the samples where the smoothed legs meet (the via points)
    for leg in legs[:-1]:
        at += len(leg.smoothed.s) - 1 if leg.smoothed is not None else 0
        joints.add(at)
    corners = sum(
        1
        for v in smoothed.violations
        if v.kind == "curvature" and math.isinf(v.value) and v.sample in joints
    )
    hint = (
        f"; {corners} at via points, where the legs meet at an angle (a stop and turn)"
        if corners
        else ""
    )
    return (
        f"warning: the smoothed route is not feasible ({len(smoothed.violations)} violations: "
        f"{what}{hint}); the vehicle cannot drive it as smoothed"
    )


def cmd_plan(args: argparse.Namespace) -> int:
    """Runs `offroad plan`."""
    vehicle = vehicle_from_args(args)
    planner, options, smooth, smoother = _plan_settings(args)
    spacing = _sample_spacing(args)
    opts = options_from(planner, vehicle, options)  # validates names and values before any work
    tiled = tiled_plan.plan_if_tiled(args, vehicle, planner, options)
    if tiled is not None:
        return tiled
    terrain, scenario = terrain_from_args(args)
    if scenario is not None:
        if not (args.start or args.start_xy or args.start_lonlat):
            args.start = ",".join(map(str, scenario.start))
        if not (args.goal or args.goal_xy or args.goal_lonlat):
            args.goal = ",".join(map(str, scenario.goal))
    points = point_args(args)
    waypoints = [resolve_point(terrain.dem, point) for point in points]
    router = None
    if args.router_cache:
        planner = args.planner or "optimal"
        router, line = cached_router(args.router_cache, terrain, vehicle=vehicle, **options)
        print(line, file=sys.stderr)
    try:
        # A blocked point names itself as given and says why (exit 1, one line).
        check_waypoints(
            terrain,
            waypoints,
            vehicle,
            inflate=opts.inflate_by_vehicle,
            names=_point_names(points, waypoints),
        )
        result = plan_route(
            terrain,
            waypoints,
            planner=planner,  # type: ignore[arg-type]
            vehicle=vehicle,
            smooth=smooth,
            smoother=smoother,  # type: ignore[arg-type]
            sample_spacing_m=spacing,
            router=router,
            **options,
        )
    except PlanningError as e:
        reason = next((r for cls, r in REASONS.items() if isinstance(e, cls)), "no_path")
        if args.json:
            print(routes.dumps(routes.failure_document(planner, reason, str(e))))
        print(f"no path ({reason}): {e}", file=sys.stderr)
        return EXIT_NO_PATH
    smoothed = result.smoothed
    risk_weight = result.options.risk_weight if result.options is not None else 0.0
    raw_metrics = evaluate(terrain, result, vehicle=vehicle, risk_weight=risk_weight)
    metrics = (
        evaluate(terrain, smoothed, vehicle=vehicle, risk_weight=risk_weight)
        if smoothed
        else raw_metrics
    )
    config = effective_config(terrain.params, terrain.seed, vehicle, result, smooth, smoother)
    if args.out:
        doc = routes.route_geojson(terrain, result, metrics, smoothed, raw_metrics, config=config)
        _atomic.write_text(args.out, routes.dumps(doc))
    if args.csv:
        text = (
            routes.route_csv(smoothed) if smoothed is not None else routes.grid_csv(terrain, result)
        )
        _atomic.write_text(args.csv, text)
    if args.plot:
        write_route_figure(args.plot, terrain, result, smoothed)
    if args.json:
        print(routes.dumps(routes.plan_document(terrain, result, metrics, smoothed, config=config)))
    else:
        m = metrics
        legs = f"{len(result.legs)} legs, " if len(result.legs) > 1 else ""
        print(
            f"{result.planner}: {legs}{len(result.cells)} cells, {result.search_nodes} search "
            f"nodes, search {result.search_time_ms:.2f} ms"
        )
        gap = result.gap_bound
        proven = (
            f" (grid path J {result.cost_j:.1f}: at most {gap:.2%} above the optimum, proven)"
            if gap is not None and math.isfinite(gap)
            else ""
        )
        print(
            f"  length {m.length_2d_m:.2f} m (3D {m.length_3d_m:.2f} m), terrain cost {m.terrain_cost:.1f}, "
            f"J {m.cost_j:.1f}{proven}, max slope {m.max_slope_percent:.1f} %"
        )
        if len(result.legs) > 1:
            for i, (leg, lm) in enumerate(zip(result.legs, result.leg_metrics, strict=True), 1):
                print(
                    f"  leg {i}: {tuple(map(int, leg.cells[0]))} -> {tuple(map(int, leg.cells[-1]))}, "
                    f"{lm.length_2d_m:.2f} m, J {lm.cost_j:.1f}"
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
    if smoothed is not None and not smoothed.feasible:
        print(_infeasible_line(smoothed, result.legs), file=sys.stderr)
        if args.require_feasible:
            return EXIT_INFEASIBLE
    return EXIT_OK

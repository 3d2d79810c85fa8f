"""What every `offroad` subcommand shares: exit codes, the usage error, the parser
class, and the terrain options (a DEM file or a built-in scenario, plus the cost
model's switches) with the code that turns them into a :class:`Terrain`."""

from __future__ import annotations

import argparse
import math
from dataclasses import replace
from pathlib import Path
from typing import Any, NoReturn

from offroad import configfile, io, landcover, scenarios
from offroad.config import CostParams, Vehicle
from offroad.configfile import RunConfig
from offroad.scenarios import Scenario
from offroad.terrain import Terrain

__all__ = [
    "COST_OPTIONS",
    "EXIT_BAD_INPUT",
    "EXIT_INFEASIBLE",
    "EXIT_NO_PATH",
    "EXIT_OK",
    "Parser",
    "UsageError",
    "add_dem_arguments",
    "add_terrain_options",
    "config_from_args",
    "cost_params_from_args",
    "seed_from_args",
    "terrain_from_args",
]

EXIT_OK = 0
EXIT_NO_PATH = 1
EXIT_BAD_INPUT = 2
#: `offroad plan --require-feasible` when the smoothed route is not feasible.
EXIT_INFEASIBLE = 3


class UsageError(Exception):
    """Bad command-line usage (exit 2)."""


class Parser(argparse.ArgumentParser):
    """argparse with one-line errors (no usage dump) and exit status 2."""

    def error(self, message: str) -> NoReturn:
        raise UsageError(f"{self.prog}: {message}")


#: The cost-model options of every subcommand: option, CostParams field, type,
#: help (the default is appended from ``CostParams()``), choices.
COST_OPTIONS: tuple[tuple[str, str, type, str, tuple[str, ...] | None], ...] = (
    ("--water-level-m", "water_level_m", float, "cells below this elevation are water", None),
    ("--max-slope-percent", "max_gradeability_percent", float, "max gradeability, percent", None),
    ("--slope-method", "slope_method", str, "slope method", ("paper", "horn")),
    (
        "--undulation-method",
        "undulation_method",
        str,
        "undulation measure behind 'undulating' (roughness for coarse DEMs)",
        ("sigma", "roughness"),
    ),
    (
        "--undulation-threshold-m",
        "undulation_threshold_m",
        float,
        "a passable cell whose undulation measure exceeds this is undulating, metres "
        "(fit it to the cell size: docs/terrain.md)",
        None,
    ),
    (
        "--rho-obs-m",
        "rho_obs_m",
        float,
        "reach of the impassable cells' repulsive potential, metres",
        None,
    ),
    ("--rho-und-m", "rho_und_m", float, "reach of the undulating cells' potential, metres", None),
)


def _default_text(value: object) -> str:
    if value is None:
        return "off"
    return f"{value:g}" if isinstance(value, float) else str(value)


def add_terrain_options(p: argparse.ArgumentParser) -> None:
    """Adds the 'terrain model' option group: seed, the cost model's options
    (:data:`COST_OPTIONS`), the surface and obstacle rasters and the configuration file."""
    g = p.add_argument_group("terrain model")
    g.add_argument(
        "--seed",
        type=int,
        default=None,
        help="seed of the sampled rolling resistance (default 0)",
    )
    defaults = CostParams()
    for option, name, kind, text, choices in COST_OPTIONS:
        g.add_argument(
            option,
            dest=name,
            metavar=None if choices else option[2:].upper().replace("-", "_"),
            type=kind,
            choices=choices,
            default=None,
            # argparse %-formats help strings: a literal % must be doubled.
            help=f"{text} (default {_default_text(getattr(defaults, name))})".replace("%", "%%"),
        )
    g.add_argument(
        "--surface", type=Path, default=None, help="raster of surface class codes (same grid)"
    )
    g.add_argument(
        "--obstacles", type=Path, default=None, help="raster of obstacles (non-zero = blocked)"
    )
    g.add_argument(
        "--landcover",
        type=Path,
        metavar="FILE",
        default=None,
        help="raster of land-cover class codes in any CRS and resolution (reprojected onto the "
        "DEM grid, nearest neighbour); replaces --surface; needs --landcover-table",
    )
    g.add_argument(
        "--landcover-table",
        metavar="worldcover|nlcd|TABLE.toml",
        default=None,
        help="class table of --landcover: a preset (worldcover: ESA WorldCover, nlcd: USGS NLCD) "
        'or a TOML file whose [landcover] table maps codes to classes (30 = "dirt")',
    )
    g.add_argument(
        "--obstacles-vector",
        type=Path,
        metavar="FILE",
        action="append",
        default=None,
        help="vector obstacles (GeoJSON, GeoPackage, Shapefile; polygons, lines, points) in any "
        "CRS, rasterized with every touched cell blocked; repeatable; needs offroad[vector]",
    )
    g.add_argument(
        "--obstacle-buffer-m",
        type=float,
        metavar="M",
        default=0.0,
        help="grow every vector obstacle by this many metres (default 0)",
    )
    g.add_argument(
        "--obstacle-point-radius-m",
        type=float,
        metavar="R",
        default=io.DEFAULT_POINT_RADIUS_M,
        help=f"radius of point obstacles (trees, posts), metres (default {io.DEFAULT_POINT_RADIUS_M:g})",
    )
    g.add_argument(
        "--config",
        type=Path,
        metavar="FILE",
        default=None,
        help="TOML file with [cost], [vehicle] and [plan] tables (options given here override it)",
    )


#: The vehicle options: option, `Vehicle` field, help (the default is appended from
#: ``Vehicle()``). One row per option: a new Vehicle field needs only a new row.
VEHICLE_OPTIONS: tuple[tuple[str, str, str], ...] = (
    ("--vehicle-width-m", "width_m", "track width, m"),
    ("--wheelbase-m", "wheelbase_m", "wheelbase, m"),
    ("--max-steering-deg", "max_steering_deg", "max front-wheel steering angle, degrees"),
    ("--max-curvature", "max_curvature_per_m", "curvature limit, 1/m"),
    ("--safety-distance-m", "safety_distance_m", "clearance kept beyond half the width, m"),
    ("--max-pitch-up-percent", "max_pitch_up_percent", "steepest climb along the heading, %"),
    ("--max-pitch-down-percent", "max_pitch_down_percent", "steepest descent along the heading, %"),
    ("--max-roll-percent", "max_roll_percent", "steepest side slope across the heading, %"),
    ("--roll-penalty", "roll_penalty", "cost per metre roll_penalty*(roll%/100)^2"),
)


def add_vehicle_options(group: Any) -> None:
    """Adds :data:`VEHICLE_OPTIONS` to an argument group (each `--x` to ``vehicle_<field>``)."""
    defaults = Vehicle()
    for option, name, text in VEHICLE_OPTIONS:
        value = getattr(defaults, name)
        group.add_argument(
            option,
            dest=f"vehicle_{name}",
            metavar=option[2:].upper().replace("-", "_"),
            type=float,
            default=None,
            # argparse %-formats help strings: a literal % must be doubled.
            help=f"{text} (default {'off' if value is None else f'{value:g}'})".replace("%", "%%"),
        )


def vehicle_from_args(args: argparse.Namespace) -> Vehicle:
    """``--config``'s [vehicle] with the vehicle options on top (:data:`VEHICLE_OPTIONS`)."""
    config = config_from_args(args)
    base = config.vehicle() if config is not None else Vehicle()
    changes = {
        name: getattr(args, f"vehicle_{name}")
        for _, name, _ in VEHICLE_OPTIONS
        if getattr(args, f"vehicle_{name}", None) is not None
    }
    return replace(base, **changes) if changes else base


def add_dem_arguments(p: argparse.ArgumentParser) -> None:
    """Adds the DEM argument and `--scenario`, the two ways to name the terrain."""
    p.add_argument("dem", nargs="?", type=Path, help="DEM file (.tif, .asc, .npy, .npz)")
    p.add_argument(
        "--scenario", help="a built-in scenario instead of a DEM: paper-50, paper-100, paper-200"
    )
    p.add_argument(
        "--cell-size-m",
        type=_cell_size,
        metavar="M|DX,DY",
        default=None,
        help="cell size in metres of a DEM that carries none (.npy, .npz without cell_size_m, "
        "plain TIFF): one number or dx,dy (default: 1 m, with a warning)",
    )
    p.add_argument(
        "--reproject",
        metavar="utm|CRS",
        default=None,
        help="warp a georeferenced DEM onto square metre cells of a projected CRS first: utm "
        "(the zone of its centre) or e.g. EPSG:32633; metre-true cells on every row of a "
        "geographic DEM. Cells, x,y and the outputs are then those of the new grid",
    )


def _cell_size(text: str) -> float | tuple[float, float]:
    parts = text.replace(" ", "").split(",")
    try:
        values = [float(v) for v in parts]
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"must be a number or dx,dy in metres, got '{text}'"
        ) from None
    if len(values) not in (1, 2) or not all(math.isfinite(v) and v > 0 for v in values):
        raise argparse.ArgumentTypeError(f"must be one or two positive numbers, got '{text}'")
    return values[0] if len(values) == 1 else (values[0], values[1])


def config_from_args(args: argparse.Namespace) -> RunConfig | None:
    """The configuration file of ``--config`` (parsed once and kept on ``args``)."""
    path = getattr(args, "config", None)
    if path is None:
        return None
    cached = getattr(args, "_config", None)
    if cached is None:
        cached = configfile.load(path)
        args._config = cached
    return cached


def cost_params_from_args(args: argparse.Namespace, base: CostParams | None = None) -> CostParams:
    """The CostParams the terrain options ask for, on top of `base` (and of the
    ``[cost]`` table of ``--config``, which the options override)."""
    params = CostParams() if base is None else base
    config = config_from_args(args)
    if config is not None:
        params = config.cost_params(params)
    changes: dict[str, Any] = {}
    for _, name, *_ in COST_OPTIONS:
        value = getattr(args, name, None)
        if value is not None:
            changes[name] = value
    return replace(params, **changes) if changes else params


def seed_from_args(args: argparse.Namespace) -> int:
    """``--seed``, else the ``[cost] seed`` of ``--config``, else 0."""
    if getattr(args, "seed", None) is not None:
        return int(args.seed)
    config = config_from_args(args)
    return config.seed if config is not None and config.seed is not None else 0


def terrain_from_args(args: argparse.Namespace) -> tuple[Terrain, Scenario | None]:
    """Builds the Terrain of a DEM file or of `--scenario paper-N` (then also returns
    the scenario, whose start and goal are the defaults)."""
    seed = seed_from_args(args)
    if getattr(args, "scenario", None):
        name = args.scenario
        if not name.startswith("paper-") or not name[6:].isdigit():
            raise UsageError(
                f"unknown scenario '{name}'; use paper-50, paper-100, paper-200 or paper-N"
            )
        if getattr(args, "cell_size_m", None) is not None:
            raise UsageError("--cell-size-m is for a DEM file; a scenario has 1 m cells")
        if getattr(args, "reproject", None) is not None:
            raise UsageError("--reproject is for a georeferenced DEM file, not a scenario")
        for option in ("landcover", "obstacles_vector"):
            if getattr(args, option, None):
                raise UsageError(f"--{option.replace('_', '-')} is for a DEM file, not a scenario")
        sc = scenarios.paper(int(name[6:]), seed=seed)
        params = cost_params_from_args(args, sc.terrain.params)
        if params == sc.terrain.params:
            return sc.terrain, sc
        t = sc.terrain
        terrain = Terrain(
            t.dem,
            surface=t.surface,
            rolling_resistance=t.rolling_resistance if seed == t.seed else None,
            obstacles=None,
            params=params,
            seed=seed,
        )
        return terrain, sc
    if args.dem is None:
        raise UsageError("give a DEM file or --scenario")
    dem = io.load_dem(
        args.dem,
        cell_size_m=getattr(args, "cell_size_m", None),
        reproject=getattr(args, "reproject", None),
    )
    surface = io.load_raster_like(args.surface, dem, "surface") if args.surface else None
    raster = io.load_raster_like(args.obstacles, dem, "obstacles") if args.obstacles else None
    obstacles = None if raster is None else raster != 0
    cover = getattr(args, "landcover", None)
    table = getattr(args, "landcover_table", None)
    if cover is not None and surface is not None:
        raise UsageError("give --surface or --landcover, not both")
    if (cover is None) != (table is None):
        raise UsageError(
            "--landcover needs --landcover-table (worldcover, nlcd or a TOML file)"
            if table is None
            else "--landcover-table is given without --landcover"
        )
    for path in getattr(args, "obstacles_vector", None) or ():
        for option in ("obstacle_buffer_m", "obstacle_point_radius_m"):
            value = getattr(args, option)
            if not (math.isfinite(value) and value >= 0):
                raise UsageError(f"--{option.replace('_', '-')} must be >= 0, got {value:g}")
        try:
            mask = io.rasterize_obstacles(
                dem,
                path,
                buffer_m=args.obstacle_buffer_m,
                point_radius_m=args.obstacle_point_radius_m,
            )
        except io.MissingExtraError as exc:
            raise UsageError(f"--obstacles-vector: {exc}") from None
        obstacles = mask if obstacles is None else obstacles | mask
    params = cost_params_from_args(args)
    if cover is not None:
        surface, blocked = landcover.landcover_layers(dem, cover, str(table), params)
        obstacles = blocked if obstacles is None else obstacles | blocked
    return Terrain(dem, surface=surface, obstacles=obstacles, params=params, seed=seed), None

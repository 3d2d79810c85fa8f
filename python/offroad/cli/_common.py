"""What every `offroad` subcommand shares: exit codes, the usage error, the parser
class, and the terrain options (a DEM file or a built-in scenario, plus the cost
model's switches) with the code that turns them into a :class:`Terrain`."""

from __future__ import annotations

import argparse
from dataclasses import replace
from pathlib import Path
from typing import Any, NoReturn

from offroad import io, scenarios
from offroad.config import CostParams
from offroad.scenarios import Scenario
from offroad.terrain import Terrain

__all__ = [
    "EXIT_BAD_INPUT",
    "EXIT_NO_PATH",
    "EXIT_OK",
    "Parser",
    "UsageError",
    "add_dem_arguments",
    "add_terrain_options",
    "cost_params_from_args",
    "terrain_from_args",
]

EXIT_OK = 0
EXIT_NO_PATH = 1
EXIT_BAD_INPUT = 2


class UsageError(Exception):
    """Bad command-line usage (exit 2)."""


class Parser(argparse.ArgumentParser):
    """argparse with one-line errors (no usage dump) and exit status 2."""

    def error(self, message: str) -> NoReturn:
        raise UsageError(f"{self.prog}: {message}")


def add_terrain_options(p: argparse.ArgumentParser) -> None:
    """Adds the 'terrain model' option group: seed, water level, gradeability, slope
    and undulation methods, surface and obstacle rasters."""
    g = p.add_argument_group("terrain model")
    g.add_argument(
        "--seed", type=int, default=0, help="seed of the sampled rolling resistance (default 0)"
    )
    g.add_argument(
        "--water-level-m",
        type=float,
        default=None,
        help="cells below this elevation are water (default: off)",
    )
    g.add_argument(
        "--max-slope-percent",
        type=float,
        default=None,
        help="max gradeability, percent (default 40)",
    )
    g.add_argument(
        "--slope-method",
        choices=("paper", "horn"),
        default=None,
        help="slope method (default paper)",
    )
    g.add_argument(
        "--undulation-method",
        choices=("sigma", "roughness"),
        default=None,
        help="undulation measure behind 'undulating' (default sigma; roughness for coarse DEMs)",
    )
    g.add_argument(
        "--surface", type=Path, default=None, help="raster of surface class codes (same grid)"
    )
    g.add_argument(
        "--obstacles", type=Path, default=None, help="raster of obstacles (non-zero = blocked)"
    )


def add_dem_arguments(p: argparse.ArgumentParser) -> None:
    """Adds the DEM argument and `--scenario`, the two ways to name the terrain."""
    p.add_argument("dem", nargs="?", type=Path, help="DEM file (.tif, .asc, .npy, .npz)")
    p.add_argument(
        "--scenario", help="a built-in scenario instead of a DEM: paper-50, paper-100, paper-200"
    )


def cost_params_from_args(args: argparse.Namespace, base: CostParams | None = None) -> CostParams:
    """The CostParams the terrain options ask for, on top of `base`."""
    params = CostParams() if base is None else base
    changes: dict[str, Any] = {}
    if args.water_level_m is not None:
        changes["water_level_m"] = args.water_level_m
    if args.max_slope_percent is not None:
        changes["max_gradeability_percent"] = args.max_slope_percent
    if args.slope_method is not None:
        changes["slope_method"] = args.slope_method
    if args.undulation_method is not None:
        changes["undulation_method"] = args.undulation_method
    return replace(params, **changes) if changes else params


def terrain_from_args(args: argparse.Namespace) -> tuple[Terrain, Scenario | None]:
    """Builds the Terrain of a DEM file or of `--scenario paper-N` (then also returns
    the scenario, whose start and goal are the defaults)."""
    if getattr(args, "scenario", None):
        name = args.scenario
        if not name.startswith("paper-") or not name[6:].isdigit():
            raise UsageError(
                f"unknown scenario '{name}'; use paper-50, paper-100, paper-200 or paper-N"
            )
        sc = scenarios.paper(int(name[6:]), seed=args.seed)
        params = cost_params_from_args(args, sc.terrain.params)
        if params == sc.terrain.params:
            return sc.terrain, sc
        t = sc.terrain
        terrain = Terrain(
            t.dem,
            surface=t.surface,
            rolling_resistance=t.rolling_resistance if args.seed == t.seed else None,
            obstacles=None,
            params=params,
            seed=args.seed,
        )
        return terrain, sc
    if args.dem is None:
        raise UsageError("give a DEM file or --scenario")
    dem = io.load_dem(args.dem)
    surface = io.load_raster_like(args.surface, dem, "surface") if args.surface else None
    obstacles = io.load_raster_like(args.obstacles, dem, "obstacles") if args.obstacles else None
    return Terrain(
        dem,
        surface=surface,
        obstacles=None if obstacles is None else obstacles != 0,
        params=cost_params_from_args(args),
        seed=args.seed,
    ), None

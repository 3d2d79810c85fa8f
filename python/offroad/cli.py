"""The `offroad` command line.

Every command reports bad input as one line on stderr and exits 2; a path that
cannot be found exits 1 with the reason. Only this module prints.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

from offroad.errors import OffroadError, PlanningError

EXIT_OK = 0
EXIT_NO_PATH = 1
EXIT_BAD_INPUT = 2


class UsageError(Exception):
    """Bad command-line usage (exit 2)."""


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors (no usage dump) and exit status 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        raise UsageError(f"{self.prog}: {message}")


def _add_terrain_options(p: argparse.ArgumentParser) -> None:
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


def cost_params_from_args(args: argparse.Namespace, base=None):
    """The CostParams the terrain options ask for, on top of `base`."""
    from dataclasses import replace

    from offroad.config import CostParams

    params = CostParams() if base is None else base
    changes = {}
    if args.water_level_m is not None:
        changes["water_level_m"] = args.water_level_m
    if args.max_slope_percent is not None:
        changes["max_gradeability_percent"] = args.max_slope_percent
    if args.slope_method is not None:
        changes["slope_method"] = args.slope_method
    if args.undulation_method is not None:
        changes["undulation_method"] = args.undulation_method
    return replace(params, **changes) if changes else params


def terrain_from_args(args: argparse.Namespace):
    """Builds the Terrain of a DEM file or of `--scenario paper-N`."""
    from offroad import io, scenarios
    from offroad.terrain import Terrain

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
    if obstacles is not None:
        obstacles = obstacles != 0
    return Terrain(
        dem,
        surface=surface,
        obstacles=obstacles,
        params=cost_params_from_args(args),
        seed=args.seed,
    ), None


def cmd_layers(args: argparse.Namespace) -> int:
    """`offroad layers`: write the layer figures (PNG) and the layers (GeoTIFF)."""
    from offroad import io, plot, scenarios

    terrain, _ = terrain_from_args(args)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    pngs = plot.write_layer_figures(terrain, out)
    tifs = [] if args.no_geotiff else io.write_layers(terrain, out)
    fractions = scenarios.layer_fractions(terrain)
    r, c = terrain.shape
    dx, dy = terrain.cell_size_m
    print(
        f"terrain: {r} x {c} cells of {dx:g} x {dy:g} m, layers built in {terrain.build_time_ms:.1f} ms"
    )
    print("  " + ", ".join(f"{k} {v:.1%}" for k, v in fractions.items() if v > 0))
    for p in [*pngs, *tifs]:
        print(f"wrote {p}")
    return EXIT_OK


def cmd_demo(args: argparse.Namespace) -> int:
    """`offroad demo`: the paper's 200 m scenario, end to end."""
    from offroad.demo import run_demo

    return run_demo(Path(args.out), size_m=args.size, seed=args.seed, out=print)


def build_parser() -> argparse.ArgumentParser:
    from offroad import __version__

    parser = _Parser(
        prog="offroad",
        description="Global path planning for off-road vehicles over a DEM (TA-BVNS-A* and an exact optimal planner).",
        epilog="Run 'offroad COMMAND --help' for a command's options and examples.",
    )
    parser.add_argument("--version", action="version", version=f"offroad {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)

    p = sub.add_parser(
        "layers",
        help="build the terrain layers of a DEM and write them as PNG figures and GeoTIFFs",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="examples:\n  offroad layers --scenario paper-200 --out layers/\n"
        "  offroad layers dem.tif --undulation-method roughness --out layers/",
    )
    p.add_argument("dem", nargs="?", type=Path, help="DEM file (.tif, .asc, .npy, .npz)")
    p.add_argument(
        "--scenario", help="a built-in scenario instead of a DEM: paper-50, paper-100, paper-200"
    )
    p.add_argument("--out", type=Path, default=Path("offroad-layers"), help="output directory")
    p.add_argument("--no-geotiff", action="store_true", help="write only the PNG figures")
    _add_terrain_options(p)
    p.set_defaults(func=cmd_layers)

    from offroad import cli_paper, cli_plan

    cli_plan.add_parser(sub, _add_terrain_options)
    cli_paper.add_parser(sub)

    p = sub.add_parser(
        "demo",
        help="run the built-in paper scenario end to end and write its figures",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="example:\n  offroad demo --out offroad-demo/",
    )
    p.add_argument("--out", type=Path, default=Path("offroad-demo"), help="output directory")
    p.add_argument("--size", type=int, default=200, help="map size in metres (default 200)")
    p.add_argument("--seed", type=int, default=0, help="scenario seed (default 0)")
    p.set_defaults(func=cmd_demo)
    return parser


#: Options whose value may start with a minus sign (negative coordinates).
_POINT_OPTIONS = frozenset(
    f"--{w}{k}"
    for w in ("start", "goal", "start-xy", "goal-xy", "start-lonlat", "goal-lonlat")
    for k in ("",)
)


def _join_negative_values(argv: Sequence[str]) -> list[str]:
    """`--start-xy -84.4,36.7` → `--start-xy=-84.4,36.7`: argparse would take the value for an option."""
    out: list[str] = []
    it = iter(argv)
    for a in it:
        if a in _POINT_OPTIONS:
            nxt = next(it, None)
            if nxt is None:
                out.append(a)
            elif nxt.startswith("-") and len(nxt) > 1 and (nxt[1].isdigit() or nxt[1] == "."):
                out.append(f"{a}={nxt}")
            else:
                out.extend([a, nxt])
        else:
            out.append(a)
    return out


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the `offroad` console script."""
    try:
        parser = build_parser()
        args = parser.parse_args(_join_negative_values(sys.argv[1:] if argv is None else argv))
        func: Callable[[argparse.Namespace], int] | None = getattr(args, "func", None)
        if func is None:
            parser.print_help()
            return EXIT_BAD_INPUT
        return func(args)
    except UsageError as e:
        print(f"error: {e}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except PlanningError as e:
        print(f"no path: {e}", file=sys.stderr)
        return EXIT_NO_PATH
    except OffroadError as e:
        print(f"error: {e}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except OSError as e:
        print(f"error: {e}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())

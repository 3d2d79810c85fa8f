"""`offroad layers`: build the terrain layers of a DEM and write them as PNG
figures and GeoTIFFs."""

from __future__ import annotations

import argparse
from pathlib import Path

from offroad import io, scenarios
from offroad.cli._common import EXIT_OK, add_dem_arguments, add_terrain_options, terrain_from_args
from offroad.plot import write_layer_figures

__all__ = ["add_parser", "cmd_layers"]


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Registers `offroad layers` (func=cmd_layers) on the subcommand parsers `sub`."""
    p = sub.add_parser(
        "layers",
        help="build the terrain layers of a DEM and write them as PNG figures and GeoTIFFs",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="examples:\n  offroad layers --scenario paper-200 --out layers/\n"
        "  offroad layers dem.tif --undulation-method roughness --out layers/",
    )
    add_dem_arguments(p)
    p.add_argument("--out", type=Path, default=Path("offroad-layers"), help="output directory")
    p.add_argument("--no-geotiff", action="store_true", help="write only the PNG figures")
    add_terrain_options(p)
    p.set_defaults(func=cmd_layers)


def cmd_layers(args: argparse.Namespace) -> int:
    """Runs `offroad layers`: write the layer figures (PNG) and the layers (GeoTIFF)."""
    terrain, _ = terrain_from_args(args)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    pngs = write_layer_figures(terrain, out)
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

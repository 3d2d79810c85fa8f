"""`offroad layers`: build the terrain layers of a DEM and write them as PNG
figures and GeoTIFFs; with `--tiled`, tile by tile on Dask into one GeoTIFF
(:func:`offroad.tiled.build_layers`, for DEMs larger than memory)."""

from __future__ import annotations

import argparse
from pathlib import Path

from offroad import io, scenarios
from offroad.cli._common import (
    EXIT_OK,
    UsageError,
    add_dem_arguments,
    add_terrain_options,
    cost_params_from_args,
    seed_from_args,
    terrain_from_args,
)
from offroad.plot import write_layer_figures

__all__ = ["add_parser", "cmd_layers"]

#: `--out` when it is not given: a directory, or with `--tiled` the GeoTIFF.
DEFAULT_OUT = Path("offroad-layers")
DEFAULT_TILED_OUT = Path("offroad-layers.tif")
#: Options that hold a whole raster in memory: not for `--tiled` (yet).
_NOT_TILED = (
    ("scenario", "--scenario (--tiled reads a DEM file)"),
    ("landcover", "--landcover"),
    ("obstacles_vector", "--obstacles-vector"),
    ("no_geotiff", "--no-geotiff (--tiled writes only the GeoTIFF)"),
    ("reproject", "--reproject (warp the DEM first: gdalwarp -t_srs EPSG:326xx -tr M M)"),
)


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Registers `offroad layers` (func=cmd_layers) on the subcommand parsers `sub`."""
    p = sub.add_parser(
        "layers",
        help="build the terrain layers of a DEM and write them as PNG figures and GeoTIFFs",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="examples:\n  offroad layers --scenario paper-200 --out layers/\n"
        "  offroad layers dem.tif --undulation-method roughness --out layers/\n"
        "  offroad layers big.tif --tiled --out layers.tif --tile-px 1024\n"
        "  offroad layers big.tif --tiled --out layers.tif --scheduler tcp://10.0.0.5:8786",
    )
    add_dem_arguments(p)
    p.add_argument(
        "--out",
        type=Path,
        default=None,
        help=f"output directory (default {DEFAULT_OUT}/); with --tiled the GeoTIFF to write "
        f"(default {DEFAULT_TILED_OUT})",
    )
    p.add_argument("--no-geotiff", action="store_true", help="write only the PNG figures")
    g = p.add_argument_group("tiled build (DEMs larger than memory; needs offroad[dask])")
    g.add_argument(
        "--tiled",
        action="store_true",
        help="read the DEM by windows and build the layers tile by tile on Dask into one "
        "GeoTIFF, a band per layer (no figures); docs/tiled.md",
    )
    g.add_argument(
        "--tile-px",
        type=int,
        metavar="N",
        default=None,
        help="tile side in cells (default 2048)",
    )
    g.add_argument(
        "--scheduler",
        metavar="URL",
        default=None,
        help="address of a dask.distributed scheduler to run on (tcp://host:8786); "
        "default: this machine's threads",
    )
    g.add_argument("--quiet", action="store_true", help="no progress bar on stderr")
    add_terrain_options(p)
    p.set_defaults(func=cmd_layers)


def cmd_layers(args: argparse.Namespace) -> int:
    """Runs `offroad layers`: write the layer figures (PNG) and the layers (GeoTIFF)."""
    if args.tiled:
        return _cmd_tiled(args)
    for option in ("tile_px", "scheduler"):
        if getattr(args, option) is not None:
            raise UsageError(f"--{option.replace('_', '-')} is for --tiled")
    terrain, _ = terrain_from_args(args)
    out = Path(args.out or DEFAULT_OUT)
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


def _cmd_tiled(args: argparse.Namespace) -> int:
    """`offroad layers DEM --tiled`: :func:`offroad.tiled.build_layers`."""
    for option, text in _NOT_TILED:
        if getattr(args, option, None):
            raise UsageError(f"--tiled does not take {text}")
    if args.dem is None:
        raise UsageError("--tiled needs a DEM file")
    try:
        from offroad import tiled
    except ImportError as exc:
        raise UsageError(str(exc)) from None
    tile_px = 2048 if args.tile_px is None else args.tile_px
    options = {
        "params": cost_params_from_args(args),
        "seed": seed_from_args(args),
        "cell_size_m": args.cell_size_m,
        "surface": args.surface,
        "obstacles": args.obstacles,
    }
    client = None if args.scheduler is None else tiled.connect(args.scheduler)
    try:
        result = tiled.build_layers(
            args.dem,
            args.out or DEFAULT_TILED_OUT,
            tile_px=tile_px,
            client=client,
            progress=not args.quiet,
            **{k: v for k, v in options.items() if v is not None},
        )
    finally:
        if client is not None:
            client.close()
    r, c = result.shape
    dx, dy = result.cell_size_m
    where = "threads" if client is None else args.scheduler
    print(
        f"terrain: {r} x {c} cells of {dx:g} x {dy:g} m in {result.tiles} tiles "
        f"(halo {result.halo.rows} x {result.halo.cols} cells) on {where}, "
        f"layers built in {result.seconds:.1f} s"
    )
    print(f"wrote {result.path} ({len(tiled.LAYER_DTYPE.names or ())} bands)")
    return EXIT_OK

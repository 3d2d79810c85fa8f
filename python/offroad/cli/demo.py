"""`offroad demo`: the built-in paper scenario end to end (:func:`offroad.demo.run_demo`)."""

from __future__ import annotations

import argparse
from pathlib import Path

from offroad.demo import run_demo

__all__ = ["add_parser", "cmd_demo"]


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Registers `offroad demo` (func=cmd_demo) on the subcommand parsers `sub`."""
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


def cmd_demo(args: argparse.Namespace) -> int:
    """Runs `offroad demo`: the paper's scenario of `--size` metres, end to end."""
    return run_demo(Path(args.out), size_m=args.size, seed=args.seed, out=print)

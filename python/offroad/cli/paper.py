"""`offroad paper`: reproduce the paper's Tables 2-4 on many maps, test its claims map
by map, run the ablations, and draw Figures 5-12 on the first map.

Writes ``DIR/paper-results.md``, ``DIR/paper-results.json`` and the figures; with
``--json`` prints the results document (schema ``paper.schema.json``) on stdout and
nothing else there. The progress bar and the elapsed time go to stderr.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import TextIO

from offroad import _atomic
from offroad.cli._common import EXIT_OK
from offroad.paper.figures import write_figures
from offroad.paper.measure import MapRuns, default_map_runs, measure_paper
from offroad.paper.report import dumps_document, paper_document, write_results_markdown

__all__ = ["ProgressBar", "add_parser", "cmd_paper"]


def _sizes(text: str) -> tuple[int, ...]:
    try:
        sizes = tuple(int(s) for s in text.replace(" ", "").split(",") if s)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"--sizes must be integers separated by commas, got '{text}'"
        ) from None
    if not sizes or any(s < 20 for s in sizes):
        raise argparse.ArgumentTypeError(
            f"--sizes must name map sizes of at least 20 m, got '{text}'"
        )
    if len(set(sizes)) != len(sizes):
        raise argparse.ArgumentTypeError(f"--sizes names a size twice: '{text}'")
    return sizes


def _positive(flag: str) -> Callable[[str], int]:
    def parse(text: str) -> int:
        try:
            n = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{flag} must be an integer, got '{text}'") from None
        if n < 1:
            raise argparse.ArgumentTypeError(f"{flag} must be at least 1, got {n}")
        return n

    return parse


def _map_runs(text: str) -> MapRuns:
    """`N` (every size) or `SIZE:N,SIZE:N,...` (per map size in metres)."""
    if ":" not in text:
        return _positive("--map-runs")(text)
    out: dict[int, int] = {}
    for part in text.replace(" ", "").split(","):
        size, _, n = part.partition(":")
        try:
            out[int(size)] = int(n)
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"--map-runs must be N or SIZE:N,SIZE:N (e.g. 50:3,200:1), got '{text}'"
            ) from None
        if out[int(size)] < 1:
            raise argparse.ArgumentTypeError(f"--map-runs must be at least 1 per size: '{text}'")
    return out


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Registers `offroad paper` (func=cmd_paper) on the subcommand parsers `sub`."""
    defaults = ",".join(f"{s}:{default_map_runs(s)}" for s in (50, 100, 200))
    p = sub.add_parser(
        "paper",
        help="reproduce the paper's Tables 2-4 on many paper maps, test its claims, run the "
        "ablations and draw Figures 5-12",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="examples:\n  offroad paper --out docs/paper\n"
        "  offroad paper --maps 5 --sizes 50,100 --json > paper.json\n"
        "  offroad paper --maps 30 --runs 30 --map-runs 50:5,100:5,200:3",
    )
    p.add_argument(
        "--maps",
        type=_positive("--maps"),
        default=30,
        help="maps (seeds) per size: seeds SEED .. SEED+MAPS-1 (default 30)",
    )
    p.add_argument(
        "--runs",
        type=_positive("--runs"),
        default=30,
        help="timed runs of every row on the first map, the paper's protocol (default 30)",
    )
    p.add_argument(
        "--map-runs",
        type=_map_runs,
        default=None,
        help=f"timed runs of every row on each other map: N, or SIZE:N,... (default {defaults})",
    )
    p.add_argument(
        "--sizes",
        type=_sizes,
        default=(50, 100, 200),
        help="map sizes in metres (default 50,100,200)",
    )
    p.add_argument(
        "--seed",
        type=int,
        default=0,
        help="first scenario seed, the map of the figures (default 0)",
    )
    p.add_argument(
        "--out",
        type=Path,
        default=Path("offroad-paper"),
        help="output directory (default offroad-paper)",
    )
    p.add_argument(
        "--json",
        action="store_true",
        help="print the results document on stdout (paper.schema.json)",
    )
    p.set_defaults(func=cmd_paper)


class ProgressBar:
    """A one-line text progress bar on a stream (stderr), redrawn in place."""

    def __init__(self, stream: TextIO, width: int = 30) -> None:
        self.stream = stream
        self.width = width

    def __call__(self, done: int, total: int, label: str) -> None:
        """Draws the bar for `done` of `total` steps, the last one `label`."""
        filled = int(self.width * done / total) if total else self.width
        bar = "#" * filled + "-" * (self.width - filled)
        self.stream.write(f"\r[{bar}] {done}/{total} {label:<48.48}")
        if done >= total:
            self.stream.write("\n")
        self.stream.flush()


def cmd_paper(args: argparse.Namespace) -> int:
    """Runs `offroad paper`: measure, write the results and figures, report."""
    t0 = time.perf_counter()
    results = measure_paper(
        runs=args.runs,
        sizes=args.sizes,
        seed=args.seed,
        progress=ProgressBar(sys.stderr),
        maps=args.maps,
        map_runs=args.map_runs,
    )
    measured = time.perf_counter() - t0
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    doc = paper_document(results.rows, results.meta, results.map_rows)
    text = dumps_document(doc)
    written = [_atomic.write_text(out / "paper-results.json", text)]
    written.append(write_results_markdown(doc, out / "paper-results.md"))
    print("writing figures ...", file=sys.stderr)
    written += write_figures(results, out)
    print(
        f"measured {args.maps} maps x {len(args.sizes)} sizes in {measured:.1f} s, "
        f"{time.perf_counter() - t0:.1f} s in all",
        file=sys.stderr,
    )
    if args.json:
        print(text, end="")
    else:
        for path in written:
            print(f"wrote {path}")
    return EXIT_OK

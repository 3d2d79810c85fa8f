"""`offroad paper`: reproduce the paper's Tables 2-4 and Figures 5-12 on our maps.

Writes ``DIR/paper-results.md``, ``DIR/paper-results.json`` and the figures; with
``--json`` prints the results document (schema ``paper.schema.json``) on stdout and
nothing else there. The progress bar goes to stderr.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import TextIO

from offroad import _atomic
from offroad.cli._common import EXIT_OK
from offroad.paper.figures import write_figures
from offroad.paper.measure import measure_paper
from offroad.paper.report import paper_document, write_results_markdown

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
    return sizes


def _runs(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"--runs must be an integer, got '{text}'") from None
    if n < 1:
        raise argparse.ArgumentTypeError(f"--runs must be at least 1, got {n}")
    return n


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Registers `offroad paper` (func=cmd_paper) on the subcommand parsers `sub`."""
    p = sub.add_parser(
        "paper",
        help="reproduce the paper's Tables 2-4 and Figures 5-12 on the built-in paper maps",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="examples:\n  offroad paper --out docs/paper\n"
        "  offroad paper --runs 5 --sizes 50,100 --json > paper.json",
    )
    p.add_argument(
        "--runs",
        type=_runs,
        default=30,
        help="timed runs per planner and map (default 30, as the paper)",
    )
    p.add_argument(
        "--sizes",
        type=_sizes,
        default=(50, 100, 200),
        help="map sizes in metres (default 50,100,200)",
    )
    p.add_argument("--seed", type=int, default=0, help="scenario seed (default 0)")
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
        self.stream.write(f"\r[{bar}] {done}/{total} {label:<28}")
        if done >= total:
            self.stream.write("\n")
        self.stream.flush()


def cmd_paper(args: argparse.Namespace) -> int:
    """Runs `offroad paper`: measure, write the results and figures, report."""
    results = measure_paper(
        runs=args.runs, sizes=args.sizes, seed=args.seed, progress=ProgressBar(sys.stderr)
    )
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    doc = paper_document(results.rows, results.meta)
    text = json.dumps(doc, indent=1, allow_nan=False)
    written = [_atomic.write_text(out / "paper-results.json", text + "\n")]
    written.append(write_results_markdown(results.rows, results.meta, out / "paper-results.md"))
    print("writing figures ...", file=sys.stderr)
    written += write_figures(results, out)
    if args.json:
        print(text)
    else:
        for path in written:
            print(f"wrote {path}")
    return EXIT_OK

"""The `offroad` command line.

Every command reports bad input as one line on stderr and exits 2; a path that
cannot be found exits 1 with the reason. Only the modules of this package print.
One module per subcommand (:mod:`~offroad.cli.layers`, :mod:`~offroad.cli.plan`,
:mod:`~offroad.cli.cost_surface`, :mod:`~offroad.cli.paper`,
:mod:`~offroad.cli.demo`), each with an ``add_parser``
and a ``cmd_*``; what they share (exit codes, :class:`UsageError`, the terrain
options) is in :mod:`offroad.cli._common`.
"""

from __future__ import annotations

import argparse
import sys
import warnings
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from typing import TextIO

from offroad._core import __version__
from offroad.cli import cost_surface, demo, layers, paper, plan
from offroad.cli._common import (
    EXIT_BAD_INPUT,
    EXIT_INFEASIBLE,
    EXIT_NO_PATH,
    EXIT_OK,
    Parser,
    UsageError,
    add_terrain_options,
    cost_params_from_args,
    terrain_from_args,
)
from offroad.errors import OffroadError, PlanningError

__all__ = [
    "EXIT_BAD_INPUT",
    "EXIT_INFEASIBLE",
    "EXIT_NO_PATH",
    "EXIT_OK",
    "UsageError",
    "add_terrain_options",
    "build_parser",
    "cost_params_from_args",
    "main",
    "terrain_from_args",
]


def build_parser() -> argparse.ArgumentParser:
    """The `offroad` parser with its subcommands, in the order `--help` lists them."""
    parser = Parser(
        prog="offroad",
        description="Global path planning for off-road vehicles over a DEM (TA-BVNS-A* and an exact optimal planner).",
        epilog="Run 'offroad COMMAND --help' for a command's options and examples.",
    )
    parser.add_argument("--version", action="version", version=f"offroad {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=Parser)
    for command in (layers, plan, cost_surface, paper, demo):
        command.add_parser(sub)
    return parser


#: Options whose value may start with a minus sign (negative coordinates).
_POINT_OPTIONS = frozenset(
    f"--{w}{form}"
    for w in ("start", "goal", "via", *cost_surface.POINT_OPTIONS)
    for form in ("", "-xy", "-lonlat")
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


def _warning_line(message: Warning | str) -> str:
    """One line for a warning: the command-line wording when it has one."""
    cli_text = getattr(message, "cli_text", None)
    text = cli_text() if callable(cli_text) else str(message)
    return "warning: " + " ".join(text.split())


@contextmanager
def _warnings_on_stderr() -> Iterator[None]:
    """Every warning raised while a command runs is printed as one line on stderr
    (``warning: ...``, options named as on the command line), once per message."""
    seen: set[str] = set()

    def show(
        message: Warning | str,
        category: type[Warning],
        filename: str,
        lineno: int,
        file: TextIO | None = None,
        line: str | None = None,
    ) -> None:
        text = _warning_line(message)
        if text not in seen:
            seen.add(text)
            print(text, file=sys.stderr)

    with warnings.catch_warnings():
        warnings.simplefilter("always")
        warnings.showwarning = show
        yield


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the `offroad` console script."""
    try:
        parser = build_parser()
        args = parser.parse_args(_join_negative_values(sys.argv[1:] if argv is None else argv))
        func: Callable[[argparse.Namespace], int] | None = getattr(args, "func", None)
        if func is None:
            parser.print_help()
            return EXIT_BAD_INPUT
        with _warnings_on_stderr():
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

"""What a paper run was: its timing protocol (timed runs per map) and its metadata
(seeds, runs, sizes, git commit, host, CPU, load, versions and date).

The first seed's map is timed ``runs`` times (the paper's protocol, D15); every
other map ``map_runs`` times (:func:`map_runs_for`, by default
:func:`default_map_runs`). :func:`run_metadata` records both with the machine, so
the tables built later say where their times came from.

>>> map_runs_for({50: 2, 100: 5}, 100), map_runs_for(None, 50)
(5, 3)
"""

from __future__ import annotations

import datetime
import os
import platform
import subprocess
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from offroad._core import __version__
from offroad.config import Vehicle
from offroad.errors import InvalidParameterError

__all__ = [
    "MapRuns",
    "default_map_runs",
    "load_average_1m",
    "map_runs_for",
    "run_metadata",
]

#: Timed runs per map: one count for every size, or a count per map size (metres).
MapRuns = int | Mapping[int, int]


def default_map_runs(size_m: int) -> int:
    """Timed runs on each map but the first: 3 at every size.

    A map's time is the median of its runs (taken round the rows, so a change of
    load touches them alike), and the tables report the median of it over the
    maps. Measured on 2 cores shared with other work (load 1.2-2.9), two complete
    runs of 30 maps per size: with 1 run per map the per-size medians of the time
    moved by 33 % (50 m), 36 % (100 m) and 8 % (200 m) on average between the two,
    and the six time claims' counts by 4, 8 and 7 maps in all; with 3 runs by 22 %,
    11 % and 6 %, and 5, 2 and 3 maps; 5 runs did no better (7 %, 7 %, 11 %; 3, 6,
    2 maps), the load of the machine dominating. The 90 maps take about 13 s to
    measure with 3 runs (10 s with 1), most of it building the maps.

    >>> [default_map_runs(s) for s in (50, 100, 200)]
    [3, 3, 3]
    """
    if size_m < 1:
        raise InvalidParameterError(f"size_m must be >= 1, got {size_m}")
    return 3


def map_runs_for(map_runs: MapRuns | None, size_m: int) -> int:
    """The timed runs per map of `size_m` under `map_runs` (None: :func:`default_map_runs`)."""
    if map_runs is None:
        n = default_map_runs(size_m)
    elif isinstance(map_runs, Mapping):
        if size_m not in map_runs:
            raise InvalidParameterError(
                f"map_runs names no runs for the {size_m} m maps "
                f"(it has {', '.join(f'{s} m' for s in sorted(map_runs))})"
            )
        n = map_runs[size_m]
    else:
        n = map_runs
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise InvalidParameterError(f"map_runs must be >= 1 per map, got {n!r} for {size_m} m")
    return n


def _git_commit() -> str | None:
    try:
        here = Path(__file__).resolve().parent
        out = subprocess.run(
            ["git", "rev-parse", "HEAD"],
            cwd=here,
            capture_output=True,
            text=True,
            timeout=5,
            check=True,
        )
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=no"],
            cwd=here,
            capture_output=True,
            text=True,
            timeout=5,
            check=True,
        )
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout.strip() + ("-dirty" if dirty.stdout.strip() else "")


def _cpu_name() -> str:
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            for line in f:
                if line.lower().startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def load_average_1m() -> float | None:
    """The 1-minute load average of the machine (runnable processes, averaged), or
    ``None`` where the OS does not report one (Windows)."""
    try:
        return float(os.getloadavg()[0])
    except (AttributeError, OSError):
        return None


def run_metadata(
    seed: int,
    runs: int,
    sizes: Sequence[int],
    vehicle: Vehicle | None = None,
    maps: int = 1,
    map_runs: MapRuns | None = None,
) -> dict[str, Any]:
    """Seeds, runs, sizes, git commit, host, CPU, the load average now
    (``load_avg_1m_start``), versions and the UTC date of a run. `seed` is the
    first seed; the maps of each size are seeds ``seed .. seed + maps - 1``."""
    v = Vehicle() if vehicle is None else vehicle
    return {
        "seed": int(seed),
        "runs": int(runs),
        "sizes_m": [int(s) for s in sizes],
        "maps": int(maps),
        "seeds": list(range(int(seed), int(seed) + int(maps))),
        "map_runs": {str(int(s)): map_runs_for(map_runs, int(s)) for s in sizes},
        "git_commit": _git_commit(),
        "host": platform.node(),
        "cpu": _cpu_name(),
        "cpu_count": os.cpu_count(),
        "load_avg_1m_start": load_average_1m(),
        "platform": platform.platform(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "offroad": __version__,
        "date_utc": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
        "vehicle": {
            "width_m": v.width_m,
            "wheelbase_m": v.wheelbase_m,
            "max_steering_deg": v.max_steering_deg,
            "max_curvature_per_m": v.max_curvature_per_m,
        },
        "timing": "time_ms: the core's own search timer (+ filter + smooth for the filtered row); "
        "wall_ms: the Python call; layers are built once per map and timed separately; "
        "time_ms_median is a map's time in the distributions",
    }

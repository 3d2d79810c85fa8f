"""Shared helpers of the benchmark scripts: run metadata, memory, workers, JSON.

Every raw result records the seed, the git commit, the host and the CPU, so each
number can be traced to the run and the machine that produced it; measuring (the
bench_*.py scripts) is separate from building tables (`tables.py`), so a table can
be rebuilt or changed without measuring again. Peak memory is measured in a fresh
subprocess per case with `resource.getrusage(RUSAGE_SELF).ru_maxrss`, after the
inputs are loaded from a .npy file so that generating them leaves no high-water
mark behind.
"""

from __future__ import annotations

import datetime as _dt
import json
import os
import platform
import resource
import socket
import statistics
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

BENCH_DIR = Path(__file__).resolve().parent
RESULTS_DIR = BENCH_DIR / "results"
PEERS_DIR = BENCH_DIR / ".peers"


def add_peers_path() -> None:
    """Makes the peers installed with `pip install --target benchmarks/.peers` importable.

    Appended, not prepended: the environment's own numpy and scipy stay first.
    """
    if PEERS_DIR.is_dir() and str(PEERS_DIR) not in sys.path:
        sys.path.append(str(PEERS_DIR))


def cpu_model() -> str:
    """The CPU model name from /proc/cpuinfo (or platform's guess)."""
    try:
        with open("/proc/cpuinfo", encoding="ascii", errors="replace") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def git_commit() -> str:
    """The commit of the working tree (with `-dirty` when it has changes)."""
    try:
        out = subprocess.run(
            ["git", "describe", "--always", "--dirty", "--abbrev=40"],
            cwd=BENCH_DIR,
            capture_output=True,
            text=True,
            check=True,
        )
        return out.stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def metadata(seed: int, quick: bool) -> dict[str, Any]:
    """Seed, commit, host, CPU, cores, memory, versions and the date of this run."""
    import numpy as np
    import offroad
    import scipy

    mem_kib = 0
    try:
        with open("/proc/meminfo", encoding="ascii") as f:
            mem_kib = int(f.readline().split()[1])
    except (OSError, ValueError, IndexError):
        pass
    return {
        "date_utc": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
        "seed": seed,
        "quick": quick,
        "git_commit": git_commit(),
        "host": socket.gethostname(),
        "cpu": cpu_model(),
        "cores": os.cpu_count(),
        "memory_gib": round(mem_kib / 2**20, 1),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "offroad": offroad.__version__,
        "platform": platform.platform(),
        "load_average_1_5_15": list(os.getloadavg()),
    }


def rss_bytes() -> int:
    """The current resident set size of this process, bytes."""
    with open("/proc/self/statm", encoding="ascii") as f:
        resident_pages = int(f.read().split()[1])
    return resident_pages * os.sysconf("SC_PAGE_SIZE")


def peak_rss_bytes() -> int:
    """The peak resident set size of this process so far, bytes (Linux: KiB units)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024


def median_ms(fn: Any, repeats: int) -> tuple[float, list[float], Any]:
    """Median wall time of `fn()` over `repeats` calls (ms), all times, last result."""
    times = []
    result = None
    for _ in range(repeats):
        t0 = time.perf_counter()
        result = fn()
        times.append((time.perf_counter() - t0) * 1e3)
    return statistics.median(times), times, result


def run_worker(script: Path, spec: dict[str, Any], timeout_s: float = 600.0) -> dict[str, Any]:
    """Runs `script --worker SPEC` in a fresh interpreter and returns its JSON answer.

    The worker prints exactly one JSON object on its last stdout line. A failure
    is returned as `{"error": ...}` so one broken case does not end the run.
    """
    cmd = [sys.executable, str(script), "--worker", json.dumps(spec)]
    try:
        out = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout_s, check=False)
    except subprocess.TimeoutExpired:
        return {"error": f"timed out after {timeout_s:.0f} s"}
    lines = [ln for ln in out.stdout.splitlines() if ln.strip()]
    if out.returncode != 0 or not lines:
        tail = out.stderr.strip().splitlines()[-5:]
        return {"error": f"worker exited {out.returncode}: " + " | ".join(tail)}
    return json.loads(lines[-1])


def write_results(name: str, payload: dict[str, Any]) -> Path:
    """Writes `payload` to benchmarks/results/NAME.json; returns the path."""
    RESULTS_DIR.mkdir(parents=True, exist_ok=True)
    path = RESULTS_DIR / f"{name}.json"
    text = json.dumps(payload, indent=2, sort_keys=False, default=float) + "\n"
    path.write_text(text, encoding="utf-8")
    return path


def fmt_ratio(num: float, den: float) -> str:
    """`num / den` as `12.3×`, or `n/a`."""
    if not den or den != den or num != num:
        return "n/a"
    return f"{num / den:.2f}×"

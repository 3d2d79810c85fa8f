"""Ctrl-C (issue #12 item 5): SIGINT stops a long call into the core within about
a second and raises KeyboardInterrupt: the exact search on a cost raster and on a
terrain, a cost-surface flood, a Router's landmark flood, an in-memory terrain build. Each case runs in a child
process twice, once to its end (how long the call takes) and once interrupted
shortly after it starts; the interrupted call must end far sooner than a whole one."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest

SETUP = """
import sys, time
import numpy as np
import offroad
n = 1400
rng = np.random.default_rng(0)
cost = 1.0 + rng.integers(0, 13, (n, n)).astype(float)
"""

CALLS = {
    "plan_on_costmap": "offroad.plan_on_costmap(cost, (0, 0), (n - 1, n - 1), record_closed=False)",
    "cost_surface": "offroad.cost_surface_on_costmap(cost, (0, 0))",
    "optimal": "offroad.plan(terrain, (1, 1), (n - 2, n - 2), 'optimal', record_closed=False)",
    "router": "offroad.Router(terrain, landmarks=1)",
    # The in-memory layer build of a 4000² DEM (seconds), stopped between its stages.
    "terrain": "offroad.Terrain(big)",
}

BIG = """
m = 4000
big = offroad.Dem(np.cumsum(rng.normal(0, 0.02, (m, m)), axis=1), cell_size_m=1.0)
"""

TERRAIN = """
z = np.cumsum(rng.normal(0, 0.02, (n, n)), axis=1)
terrain = offroad.Terrain(offroad.Dem(z, cell_size_m=1.0))
"""


def _child(call: str) -> subprocess.Popen[str]:
    code = (
        SETUP
        + (TERRAIN if call in ("optimal", "router") else "")
        + (BIG if call == "terrain" else "")
        + textwrap.dedent(f"""
        print("start", flush=True)
        t = time.perf_counter()
        try:
            {CALLS[call]}
        except KeyboardInterrupt:
            print("interrupted", time.perf_counter() - t, flush=True)
            sys.exit(130)
        print("done", time.perf_counter() - t, flush=True)
    """)
    )
    return subprocess.Popen(
        [sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )


def _started(p: subprocess.Popen[str]) -> None:
    assert p.stdout is not None
    line = p.stdout.readline()
    assert line.strip() == "start", (line, p.stderr.read() if p.stderr else "")


@pytest.mark.skipif(os.name != "posix", reason="SIGINT to a child process")
@pytest.mark.parametrize("call", sorted(CALLS))
def test_sigint_stops_a_long_call(call):
    whole = _child(call)
    _started(whole)
    out, err = whole.communicate(timeout=600)
    assert whole.returncode == 0, err
    full_s = float(out.split()[-1])
    p = _child(call)
    _started(p)
    time.sleep(min(0.2, full_s / 10))
    sent = time.perf_counter()
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=600)
    stopped_s = time.perf_counter() - sent
    assert p.returncode == 130, (out, err)
    assert out.startswith("interrupted"), (out, err)
    # The search polls about every millisecond and the binding every 50 ms.
    assert stopped_s < max(1.0, full_s / 2), (stopped_s, full_s, out)
    if call == "terrain":  # a build of 1-2 s: without the stage checks it would run to its end
        assert stopped_s < full_s / 2, (stopped_s, full_s, out)

"""Determinism and threads: identical inputs give bit-identical outputs across runs,
processes and threads; planning on one shared Terrain from 8 threads gives the
sequential answers; and the searches really run in parallel (the GIL is released).
"""

from __future__ import annotations

import hashlib
import subprocess
import sys
import threading
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import offroad
import pytest

from tests.helpers import REPO

SIZE = 50


def _scenario():
    sc = offroad.scenarios.paper(SIZE)
    return sc.terrain, sc.start, sc.goal


def fingerprint(terrain, start, goal) -> str:
    """A SHA-256 of every layer's bytes and every planner's cells, J, node counts and
    smoothed samples: equal fingerprints mean bit-identical outputs."""
    h = hashlib.sha256()
    for name in offroad.LAYER_NAMES:
        h.update(name.encode())
        h.update(np.ascontiguousarray(terrain.layer(name)).tobytes())
    for planner in offroad.PLANNERS:
        h.update(_plan_bytes(terrain, start, goal, planner))
    return h.hexdigest()


def _plan_bytes(terrain, start, goal, planner) -> bytes:
    r = offroad.plan(terrain, start, goal, planner=planner, smooth=True)
    parts = [
        planner.encode(),
        r.cells.tobytes(),
        np.array([r.cost_j, r.terrain_cost, r.risk, r.search_cost]).tobytes(),
        np.array([r.search_nodes, r.forward_nodes, r.backward_nodes, r.pushes]).tobytes(),
        r.closed_by.tobytes(),
    ]
    sp = r.smoothed
    parts += [sp.xy.tobytes(), sp.curvature.tobytes(), sp.s.tobytes(), sp.key_cells.tobytes()]
    return b"".join(parts)


@pytest.fixture(scope="module")
def scenario():
    return _scenario()


def test_identical_across_runs(scenario) -> None:
    t, s, g = scenario
    first = fingerprint(t, s, g)
    # A second Terrain from the same inputs, not only the same object planned twice.
    t2 = offroad.scenarios.paper(SIZE).terrain
    assert fingerprint(t2, s, g) == first
    assert fingerprint(t, s, g) == first


def test_identical_across_processes(scenario) -> None:
    code = (
        "import sys; sys.path.insert(0, sys.argv[1]);"
        "from tests.test_determinism import _scenario, fingerprint;"
        "print(fingerprint(*_scenario()))"
    )
    outs = set()
    for _ in range(2):
        p = subprocess.run(
            [sys.executable, "-c", code, str(REPO)],
            capture_output=True,
            text=True,
            timeout=300,
            check=True,
        )
        outs.add(p.stdout.strip())
    assert outs == {fingerprint(*scenario)}


def test_eight_threads_on_one_shared_terrain_give_the_sequential_answers(scenario) -> None:
    t, s, g = scenario
    jobs = [p for p in offroad.PLANNERS for _ in range(2)][:8]
    sequential = [_plan_bytes(t, s, g, p) for p in jobs]
    with ThreadPoolExecutor(max_workers=8) as pool:
        threaded = list(pool.map(lambda p: _plan_bytes(t, s, g, p), jobs))
    assert threaded == sequential


def test_terrain_layers_built_in_threads_are_identical(scenario) -> None:
    t, _, _ = scenario
    dem = t.dem

    def build(_):
        u = offroad.Terrain(dem, surface=t.surface, seed=t.seed)
        return b"".join(u.layer(n).tobytes() for n in offroad.LAYER_NAMES)

    with ThreadPoolExecutor(max_workers=4) as pool:
        outs = set(pool.map(build, range(4)))
    assert len(outs) == 1


def test_the_gil_is_released_during_a_search() -> None:
    """Python code runs while a search runs in another thread: the binding releases
    the GIL around the core. No timing: with a huge switch interval the GIL changes
    hands only when a thread blocks or releases it, so the main thread can count
    only if the search released it (with the GIL held the count would be 0)."""
    cost = np.random.default_rng(0).random((800, 800)) + 0.5
    started, out = threading.Event(), []

    def work() -> None:
        started.set()
        out.append(offroad.plan_on_costmap(cost, (0, 0), (799, 799), record_closed=False).cost_j)

    old = sys.getswitchinterval()
    sys.setswitchinterval(1000.0)
    try:
        worker = threading.Thread(target=work)
        worker.start()
        started.wait()
        count = 0
        while worker.is_alive():
            count += 1
            time.sleep(0)  # lets the worker take the GIL back when its search ends
        worker.join()
    finally:
        sys.setswitchinterval(old)
    assert out and np.isfinite(out[0])
    assert count > 100, count


def test_parallel_searches_give_the_sequential_answers() -> None:
    cost = np.random.default_rng(0).random((300, 300)) + 0.5

    def one(_):
        return offroad.plan_on_costmap(cost, (0, 0), (299, 299), record_closed=False).cost_j

    sequential = [one(i) for i in range(4)]
    with ThreadPoolExecutor(max_workers=4) as pool:
        assert list(pool.map(one, range(4))) == sequential

"""Helpers shared by the tests (data paths, small random terrains, reference checks)."""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
#: Test data kept in the repository; a test that needs them fails when they are missing.
DATA = REPO / "tests" / "data"
#: One MovingAI map with its scenarios, vendored (see its README for source and licence).
MOVINGAI_VENDORED = DATA / "movingai"
#: The shared public benchmark data beside the repository: an extra, read at test time when
#: present and never copied; tests that use it skip when it is absent.
SHARED = REPO.parent / "shared"
MOVINGAI = SHARED / "benchmarks" / "movingai"


def random_terrain(
    rng: np.random.Generator,
    rows: int,
    cols: int,
    dx: float = 1.0,
    dy: float = 1.0,
    obstacle_fraction: float = 0.2,
    relief_m: float = 2.0,
):
    """A small random Terrain: smooth-ish relief, random obstacles, random surfaces."""
    import offroad

    z = rng.random((rows, cols)) * relief_m
    z = (z + np.roll(z, 1, 0) + np.roll(z, 1, 1)) / 3.0
    obstacles = rng.random((rows, cols)) < obstacle_fraction
    surface = rng.integers(0, 6, size=(rows, cols))
    dem = offroad.Dem(z, cell_size_m=(dx, dy))
    return offroad.Terrain(
        dem, surface=surface, obstacles=obstacles, seed=int(rng.integers(1 << 30))
    )


# --- An independent reference for the grid search (D4, D10 of docs/design.md) -------------

EIGHT = [(-1, -1), (-1, 0), (-1, 1), (0, -1), (0, 1), (1, -1), (1, 0), (1, 1)]
LONG = [(dr, dc) for dr in range(-2, 3) for dc in range(-2, 3) if max(abs(dr), abs(dc)) == 2]


def crossed_cells(dr: int, dc: int) -> list[tuple[int, int]]:
    """Cells other than the endpoints whose closed square meets the segment between the
    centres of (0, 0) and (dr, dc): the supercover, corner touches included."""
    out = []
    for r in range(min(0, dr), max(0, dr) + 1):
        for c in range(min(0, dc), max(0, dc) + 1):
            if (r, c) in ((0, 0), (dr, dc)):
                continue
            # Liang-Barsky clip of p(t) = t·(dr, dc), t in [0, 1], to the closed square.
            t0, t1 = 0.0, 1.0
            ok = True
            for p, q in (
                (-dr, 0 - (r - 0.5)),
                (dr, (r + 0.5) - 0),
                (-dc, 0 - (c - 0.5)),
                (dc, (c + 0.5) - 0),
            ):
                if p == 0:
                    if q < 0:
                        ok = False
                        break
                    continue
                t = q / p
                if p < 0:
                    t0 = max(t0, t)
                else:
                    t1 = min(t1, t)
            if ok and t0 <= t1 + 1e-12:
                out.append((r, c))
    return out


def move_allowed(impassable: np.ndarray, a: tuple[int, int], b: tuple[int, int]) -> bool:
    """A move is allowed when both ends and every crossed cell are inside and passable."""
    rows, cols = impassable.shape
    dr, dc = b[0] - a[0], b[1] - a[1]
    cells = [a, b] + [(a[0] + r, a[1] + c) for r, c in crossed_cells(dr, dc)]
    return all(0 <= r < rows and 0 <= c < cols and not impassable[r, c] for r, c in cells)


def d4_cost(terrain, a, b, risk_weight: float = 0.0) -> float:
    """J of the grid move a → b under D4 (every crossed cell paid, issue #10), from the
    independent reference `tests/reference_costs.py`."""
    from tests import reference_costs as ref

    return ref.move_cost(terrain, a, b, terrain.cell_size_m, risk_weight)[2]


def dijkstra_reference(
    terrain, start, goal, neighbourhood: int = 24, risk_weight: float = 0.0
) -> float:
    """The least J from start to goal: the reference's directed Dijkstra over the D4 edge
    costs of `neighbourhood` (8 or 24) moves (`tests/reference_costs.py`)."""
    from tests import reference_costs as ref

    dist = ref.dijkstra(terrain, start, terrain.cell_size_m, neighbourhood, risk_weight)
    return float(dist[goal])


def check_path(terrain, result, long_moves: bool) -> None:
    """Invariants of every found path: allowed moves only (one cell, or two with long
    moves), no impassable or corner-cut cell crossed, and `terrain_cost` = Σ D4 (the
    reference's crossed-cell cost)."""
    cells = [tuple(map(int, c)) for c in result.cells]
    imp = terrain.impassable
    for a, b in itertools.pairwise(cells):
        dr, dc = b[0] - a[0], b[1] - a[1]
        step = max(abs(dr), abs(dc))
        assert step >= 1, f"repeated cell {a}"
        assert step <= (2 if long_moves else 1), f"move {a}->{b} not allowed for {result.planner}"
        assert move_allowed(imp, a, b), f"move {a}->{b} crosses an impassable cell or cuts a corner"
    from tests import reference_costs as ref

    total = ref.path_cost(terrain, cells, terrain.cell_size_m)[0]
    assert np.isclose(result.terrain_cost, total, rtol=1e-9, atol=1e-9)


def connected(impassable: np.ndarray, a: tuple[int, int], b: tuple[int, int]) -> bool:
    """Independent reference: 8-connected BFS with D4's corner rule (a diagonal needs both
    orthogonal cells open)."""
    from collections import deque

    rows, cols = impassable.shape
    seen = np.zeros(impassable.shape, dtype=bool)
    seen[a] = True
    queue = deque([a])
    while queue:
        r, c = queue.popleft()
        if (r, c) == tuple(b):
            return True
        for dr in (-1, 0, 1):
            for dc in (-1, 0, 1):
                nr, nc = r + dr, c + dc
                if (dr, dc) == (0, 0) or not (0 <= nr < rows and 0 <= nc < cols):
                    continue
                if impassable[nr, nc] or seen[nr, nc]:
                    continue
                if dr and dc and (impassable[r, nc] or impassable[nr, c]):
                    continue
                seen[nr, nc] = True
                queue.append((nr, nc))
    return False

"""What the paper published: its row names and the numbers of its Tables 2-4.

Zhang et al., "Terrain-Adaptive Global Path Planning Method Based on
Bidirectional Variable Neighborhood Search A*", Sec. 7. Nothing here is
measured; :mod:`offroad.paper.measure` measures and :mod:`offroad.paper.report`
sets the two side by side.
"""

from __future__ import annotations

__all__ = ["FILTERED", "LABELS", "PUBLISHED", "PUBLISHED_SIZES_M", "Published"]

#: Name of the Table 4 row: TA-BVNS-A* search + node filtering (D11) + Bézier smoothing (D12).
FILTERED = "ta-bvns (filtered)"

#: The paper's name of each row.
LABELS: dict[str, str] = {
    "astar-2d": "A* (2D)",
    "astar-3d": "3D-A*",
    "ta-astar": "TA-A*",
    "ta-bvns": "TA-BVNS-A*",
    "optimal": "optimal (ours)",
    FILTERED: "TA-BVNS-A* (Filtered)",
}

#: One published row: time mean and std (ms), max path slope (%, None where the
#: paper does not report it), max steering angle (°), search nodes, path length (m).
Published = tuple[float, float, float | None, float, int, float]

#: The published values of Tables 2-4, per (map size in metres, planner).
PUBLISHED: dict[tuple[int, str], Published] = {
    (50, "astar-3d"): (6.88, 0.79, 26.72, 45.00, 1764, 72.53),
    (50, "ta-astar"): (6.57, 0.26, 22.64, 45.00, 739, 71.36),
    (50, "ta-bvns"): (1.88, 0.59, None, 90.00, 203, 72.06),
    (50, FILTERED): (8.24, 0.32, None, 33.68, 203, 73.35),
    (100, "astar-3d"): (25.67, 1.80, 42.35, 45.00, 6918, 157.15),
    (100, "ta-astar"): (18.43, 0.86, 39.90, 90.00, 4159, 165.54),
    (100, "ta-bvns"): (11.11, 0.41, None, 90.00, 687, 172.18),
    (100, FILTERED): (13.05, 1.53, None, 31.36, 687, 162.02),
    (200, "astar-3d"): (139.89, 5.76, 42.51, 45.00, 29180, 260.84),
    (200, "ta-astar"): (187.86, 8.80, 38.81, 90.00, 14453, 281.56),
    (200, "ta-bvns"): (70.38, 5.66, None, 90.00, 1709, 298.20),
    (200, FILTERED): (73.46, 3.88, None, 32.60, 1709, 269.33),
}

#: The map sizes of the paper's experiments, metres.
PUBLISHED_SIZES_M: tuple[int, ...] = (50, 100, 200)

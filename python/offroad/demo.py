"""`offroad demo`: the built-in default scenario (the paper's 200 m map), end to end."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path


def run_demo(out_dir: Path, size_m: int = 200, seed: int = 0, out: Callable[[str], None] = print) -> int:
    """Builds the paper scenario of `size_m`, writes its layer figures to `out_dir`, reports."""
    from offroad import plot, scenarios

    sc = scenarios.paper(size_m, seed=seed)
    terrain = sc.terrain
    out_dir.mkdir(parents=True, exist_ok=True)
    r, c = terrain.shape
    out(f"scenario {sc.name}: {r} x {c} cells, start {sc.start}, goal {sc.goal}")
    out(f"layers built in {terrain.build_time_ms:.1f} ms")
    fr = scenarios.layer_fractions(terrain)
    out("  " + ", ".join(f"{k} {v:.1%}" for k, v in fr.items() if v > 0))
    for p in plot.write_layer_figures(terrain, out_dir):
        out(f"wrote {p}")
    return 0

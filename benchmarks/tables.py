"""Tables from raw benchmark results (measuring is separate from building tables).

    python benchmarks/tables.py benchmarks/results/planners.json

`planner_summary` turns the raw runs of bench_planners.py into the figures the
targets speak about: cost agreement with the exact references, speed ratios
against the exact peer on the same cost model, expansions per second and bytes per cell.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

REL_TOL = 1e-9
# The peers' searches run in float32 (tcod, pyastar2d): their cost matches its
# model's exact optimum only to float32 accumulation.
REL_TOL_F32 = 1e-5
PEERS = ("scipy-avg", "scipy-dest", "skimage", "tcod", "pyastar2d")
#: (ours, the exact peer on the same cost model) of the speed target (≥ 2× faster).
SPEED_TARGETS = (
    ("offroad-costmap", "scipy-avg"),
    ("offroad-costmap-par", "scipy-avg"),
    ("offroad-optimal", "scipy-dest"),
    ("offroad-optimal-par", "scipy-dest"),
)
# (tool, reference, what is compared)
CHECKS = (
    ("offroad-costmap", "scipy-avg", "avg, no corner cutting"),
    ("offroad-costmap-par", "scipy-avg", "avg, no corner cutting, two threads"),
    ("offroad-optimal-par", "scipy-dest", "dest (D4 on flat terrain), two threads"),
    ("offroad-optimal", "scipy-dest", "dest (D4 on flat terrain), no corner cutting"),
    ("offroad-costmap-cc", "skimage", "avg, corner cutting"),
)


def rel(a: float, b: float) -> float:
    """|a − b| / |b|."""
    return abs(a - b) / abs(b) if b else abs(a - b)


def planner_summary(paper: list[dict], runs: list[dict], sizes) -> dict:
    """The summary of bench_planners' raw results (see the module doc)."""
    s: dict = {"paper": {}, "rasters": {}, "model_checks": {}}
    for p in paper:
        s["paper"][f"{p['map_m']}/{p['planner']}"] = {
            k: p[k] for k in ("median_ms", "nodes", "terrain_cost", "gap_vs_optimal")
        }
    bvns = [p for p in paper if p["map_m"] == 200 and p["planner"] == "ta-bvns"]
    s["ta_bvns_200_median_ms"] = bvns[0]["median_ms"] if bvns else None
    s["paper_deterministic"] = all(p["deterministic"] for p in paper)
    s["paper_not_below_optimal"] = all(p["not_below_optimal"] for p in paper)
    for n in sizes:
        by = {r["tool"]: r for r in runs if r["size"] == n and "error" not in r}
        e: dict = {"skipped": sorted(r["tool"] for r in runs if r["size"] == n and "error" in r)}
        for tool, ref, what in CHECKS:
            if tool in by and ref in by:
                e[f"{tool} vs {ref}"] = {
                    "model": what,
                    "rel_diff": rel(by[tool]["cost"], by[ref]["cost"]),
                    "ok": rel(by[tool]["cost"], by[ref]["cost"]) <= REL_TOL,
                }
        # The speed target is against the exact peer on the same cost model: scipy's
        # Dijkstra on a prebuilt CSR graph of the very same directed edges (the other
        # peers solve other models: corner cutting, diagonals charged like straight moves).
        peer_ms = {t: by[t]["ms"] for t in PEERS if t in by}
        e["speedup_vs"] = {}
        for ours, ref in SPEED_TARGETS:
            if ours in by and ref in by:
                e["speedup_vs"][ours] = {
                    "peer": ref,
                    "ms": by[ours]["ms"],
                    "peer_ms": by[ref]["ms"],
                    "speedup": by[ref]["ms"] / by[ours]["ms"],
                }
        if "offroad-costmap" in by and peer_ms:
            e["ratio_to_every_peer"] = {
                t: ms / by["offroad-costmap"]["ms"] for t, ms in peer_ms.items()
            }
        e["expansions_per_s"] = {
            t: r["nodes"] / (r.get("core_ms", r["ms"]) / 1e3)
            for t, r in by.items()
            if r.get("nodes") and r.get("ms")
        }
        e["bytes_per_cell"] = {t: r["bytes_per_cell"] for t, r in by.items()}
        e["ms"] = {t: r["ms"] for t, r in by.items() if t != "scipy-models"}
        s["rasters"][str(n)] = e
        if "scipy-models" in by:
            m = by["scipy-models"]
            mc = {}
            for tool, models in (
                ("skimage", ("avg-cc", "avg")),
                ("tcod", ("dest-cc", "dest")),
                ("pyastar2d", ("flat-cc", "flat")),
                ("offroad-costmap-cc", ("avg-cc", "avg")),
                ("offroad-costmap", ("avg", "avg-cc")),
            ):
                if tool in by:
                    mc[tool] = {mod: rel(by[tool]["cost"], m[mod]) for mod in models}
            s["model_checks"] = {
                "size": n,
                "exact": {k: v for k, v in m.items() if k != "ms"},
                **mc,
            }
    return s


def print_planner_summary(s: dict) -> None:
    """Prints the targets of bench_planners with PASS/FAIL."""
    v = s["ta_bvns_200_median_ms"]
    if v is not None:
        print(f"  {'PASS' if v < 1.0 else 'FAIL'}  ta-bvns on 200 m < 1 ms: {v:.3f} ms")
    print(f"  {'PASS' if s['paper_deterministic'] else 'FAIL'}  paper maps: nodes and cost fixed")
    ok = s["paper_not_below_optimal"]
    print(f"  {'PASS' if ok else 'FAIL'}  paper maps: no planner below optimal's cost")
    for n, e in s["rasters"].items():
        for key, c in e.items():
            if isinstance(c, dict) and "rel_diff" in c:
                flag = "PASS" if c["ok"] else "FAIL"
                print(f"  {flag}  {n}² {key} ({c['model']}): rel diff {c['rel_diff']:.2e}")
        for ours, d in e.get("speedup_vs", {}).items():
            sp = d["speedup"]
            print(
                f"  {'PASS' if sp >= 2.0 else 'FAIL'}  {n}² {ours} {d['ms']:.1f} ms vs {d['peer']} "
                f"(same model) {d['peer_ms']:.1f} ms: {sp:.2f}× (≥ 2×)"
            )
        if e["skipped"]:
            print(f"  NOTE  {n}² skipped: {', '.join(e['skipped'])}")
    mc = s.get("model_checks") or {}
    for tool, d in mc.items():
        if tool in ("size", "exact"):
            continue
        parts = ", ".join(f"{m}: {r:.1e}" for m, r in d.items())
        print(f"  model {mc['size']}² {tool}: rel diff to exact {parts}")


def main() -> int:
    """Re-prints the summary of a raw planners result file."""
    path = (
        Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).parent / "results/planners.json"
    )
    d = json.loads(path.read_text(encoding="utf-8"))
    sizes = sorted({r["size"] for r in d["rasters"]})
    print_planner_summary(planner_summary(d["paper"], d["rasters"], sizes))
    return 0


if __name__ == "__main__":
    sys.exit(main())

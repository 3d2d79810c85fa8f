"""The tiled path on DEMs larger than memory (issue #12 item 6): build the layers tile
by tile, then plan corner to corner in both modes, each step in its own process with
its peak RSS; the in-memory path (Terrain + optimal) side by side where it fits.

For each size the DEM is made by `make_big_dem.py` (seeded, cached in `--work`).
Corner to corner: the passable cells nearest two opposite corners. Reported per
step: wall time, peak RSS (ru_maxrss of the process, imports included), cells per
second per core (the machine's cores from `os.cpu_count()`), J and its ratio to the
exact mode's.

    python3 benchmarks/bench_tiled.py --sizes 4096 8192 [--work /tmp/offroad-big]
        [--tile-px 1024] [--plan-tile-px 1024] [--memory-gb 2] [--in-memory-up-to 8192]
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent


def _peak_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def _ends(path: str) -> tuple[tuple[int, int], tuple[int, int]]:
    """Cells near the top-left and bottom-right corners, each in the largest passable
    component of the 256² window at its corner (read by windows), the one nearest the
    corner: a corner cell walled in by steep ground would make a query without a path."""
    import numpy as np
    from offroad.tiled.layerfile import LayerFile
    from scipy import ndimage

    with LayerFile(path) as lf:
        rows, cols = lf.shape
        out = []
        for r0, c0, far in ((0, 0, False), (rows - 256, cols - 256, True)):
            blocked = lf.read((r0, r0 + 256), (c0, c0 + 256), ("impassable",))["impassable"] != 0
            labels, _ = ndimage.label(~blocked, structure=np.ones((3, 3)))
            sizes = np.bincount(labels.ravel())
            sizes[0] = 0
            cells = np.argwhere(labels == int(np.argmax(sizes)))
            d = cells.sum(axis=1)
            pick = cells[np.argmax(d)] if far else cells[np.argmin(d)]
            out.append((int(pick[0]) + r0, int(pick[1]) + c0))
        return out[0], out[1]


def _line(name: str, r: dict[str, object], cells: int, cores: int) -> str:
    if "error" in r:
        return f"  {name:8s} {r['error']}"
    rate = cells / float(r["seconds"]) / cores  # type: ignore[arg-type]
    return (
        f"  {name:8s} {r['seconds']:8.1f} s  peak {r['peak_mb']:7.0f} MB  {rate / 1e3:8.0f} k cells/s/core"
        f"  J {r['J']:.6f}  settled {r['settled']}"
    )


def worker(step: str, args: list[str]) -> dict[str, object]:
    clock = time.perf_counter()
    if step == "layers":
        from offroad.tiled import build_layers

        dem, out, tile = args
        build_layers(dem, out, tile_px=int(tile), progress=False)
        result: dict[str, object] = {}
    elif step in ("exact", "corridor"):
        from offroad.tiled import plan

        layers, tile, gb = args
        a, b = _ends(layers)
        clock = time.perf_counter()
        tiles = int(tile) or None  # 0: the mode's default tile
        r = plan(layers, a, b, mode=step, memory_gb=float(gb), tile_px=tiles, progress=False)
        result = {
            "J": r.cost_j,
            "lower_bound": r.lower_bound,
            "settled": r.search_nodes,
            "ends": [a, b],
        }
    elif step == "memory":
        import warnings

        import offroad

        dem, layers = args
        a, b = _ends(layers)
        clock = time.perf_counter()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            t = offroad.Terrain(offroad.load_dem(dem))
        r = offroad.plan(t, a, b, "optimal", record_closed=False)
        result = {"J": r.cost_j, "settled": r.search_nodes}
    else:
        raise SystemExit(f"unknown step {step}")
    result.update(seconds=time.perf_counter() - clock, peak_mb=_peak_mb())
    return result


def run(step: str, *args: object) -> dict[str, object]:
    cmd = [sys.executable, __file__, "--worker", step, *map(str, args)]
    done = subprocess.run(cmd, capture_output=True, text=True)
    if done.returncode != 0:
        tail = (done.stderr.strip().splitlines() or ["?"])[-1]
        return {"error": f"exit {done.returncode}: {tail}"}
    return json.loads(done.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[4096, 8192])
    ap.add_argument("--work", type=Path, default=Path("/tmp/offroad-big"))
    ap.add_argument("--tile-px", type=int, default=1024, help="tile of the layer build")
    ap.add_argument(
        "--plan-tile-px",
        type=int,
        default=1024,
        help="tile of the exact search (the corridor uses its default)",
    )
    ap.add_argument("--memory-gb", type=float, default=2.0)
    ap.add_argument("--in-memory-up-to", type=int, default=8192)
    ap.add_argument("--worker", nargs="+")
    a = ap.parse_args()
    if a.worker:
        print(json.dumps(worker(a.worker[0], a.worker[1:])))
        return
    cores = os.cpu_count() or 1
    a.work.mkdir(parents=True, exist_ok=True)
    print(f"load average {os.getloadavg()[0]:.2f} on {cores} cores; memory_gb {a.memory_gb}")
    for n in a.sizes:
        dem = a.work / f"dem_{n}.tif"
        if not dem.exists():
            subprocess.run(
                [sys.executable, str(HERE / "make_big_dem.py"), str(dem), "--size", str(n)],
                check=True,
            )
        layers = a.work / f"layers_{n}.tif"
        cells = n * n
        print(f"{n}x{n} = {cells / 1e6:.0f}e6 cells")
        lay = run("layers", dem, layers, a.tile_px)
        if "error" in lay:
            print(f"  layers   {lay['error']}")
            continue
        rate = cells / float(lay["seconds"]) / cores  # type: ignore[arg-type]
        print(
            f"  layers   {lay['seconds']:8.1f} s  peak {lay['peak_mb']:7.0f} MB  {rate / 1e3:8.0f} k cells/s/core"
        )
        # The corridor first: on the largest maps the exact run is the long one.
        corr = run("corridor", layers, 0, a.memory_gb)
        print(_line("corridor", corr, cells, cores), flush=True)
        exact = run("exact", layers, a.plan_tile_px, a.memory_gb)
        print(_line("exact", exact, cells, cores), flush=True)
        if "error" not in exact and "error" not in corr:
            print(
                f"  corridor/exact: {float(exact['seconds']) / float(corr['seconds']):.1f}x faster, "  # type: ignore[arg-type]
                f"J ratio {float(corr['J']) / float(exact['J']):.5f}"  # type: ignore[arg-type]
            )
        if n <= a.in_memory_up_to:
            mem = run("memory", dem, layers)
            if "error" in mem:
                print(f"  in-memory {mem['error']}")
            else:
                print(
                    f"  in-memory {mem['seconds']:7.1f} s  peak {mem['peak_mb']:7.0f} MB (layers + optimal)"
                    f"  J {mem['J']:.6f}"
                    + (
                        f"  exact/in-memory J {float(exact['J']) / float(mem['J']):.12f}"
                        if "J" in exact
                        else ""
                    )  # type: ignore[arg-type]
                )


if __name__ == "__main__":
    main()

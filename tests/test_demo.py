"""offroad demo: writes its figures and prints the table (50 m map to stay fast)."""

from __future__ import annotations

import offroad
from offroad import demo

from .test_plot import png_size


def test_demo_writes_files_and_prints_table(tmp_path):
    lines: list[str] = []
    assert demo.run_demo(tmp_path, size_m=50, seed=0, out=lines.append) == 0
    text = "\n".join(lines)
    head = next(ln for ln in lines if ln.startswith("planner"))
    for col in ("nodes", "time ms", "length m", "J", "gap", "slope %", "steer deg", "feasible"):
        assert col in head
    names = [
        *offroad.PLANNERS,
        "ta-bvns + bezier",
        "ta-bvns + g2",
        "optimal + bezier",
        "optimal + g2",
    ]
    table = [ln for ln in lines if ln.split(" ")[0] in offroad.PLANNERS]
    assert [ln[:18].strip() for ln in table] == names
    (opt,) = [ln for ln in table if ln.startswith("optimal ") and "+" not in ln[:18]]
    assert "+0.0%" in opt
    expected = [
        "map.png",
        "slope.png",
        "roughness.png",
        "potential.png",
        "surface3d.png",
        *(f"route_{p}.png" for p in offroad.PLANNERS),
        "route_ta-bvns_bezier.png",
        "route_ta-bvns_g2.png",
        "route_optimal_bezier.png",
        "route_optimal_g2.png",
    ]
    for name in expected:
        assert f"wrote {tmp_path / name}" in text
        w, h = png_size(tmp_path / name)
        assert w > 300 and h > 300


def test_format_table_exact():
    row = {
        "planner": "optimal",
        "search_nodes": 1234,
        "time_ms_mean": 0.5,
        "path_length_m": 61.414,
        "cost_j": 167.56,
        "optimality_gap": 0.0,
        "max_slope_percent": 20.144,
        "max_steering_deg": 45.0,
        "feasible": False,
    }
    head, rule, line = demo.format_table([row])
    assert len(rule) == len(head) == len(line)
    assert line.split() == [
        "optimal",
        "1,234",
        "0.50",
        "61.41",
        "167.6",
        "+0.0%",
        "20.14",
        "45.0",
        "no",
    ]
    inf_row = {**row, "cost_j": float("inf"), "feasible": True}
    assert demo.format_table([inf_row])[2].split()[4:] == ["inf", "+0.0%", "20.14", "45.0", "yes"]

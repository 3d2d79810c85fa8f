"""The Markdown tables of ``paper-results.md``, and how they write a number.

The first seed's map against the published values (:func:`published_table`,
Tables 2-4 of the paper; :func:`full_table`, every row and metric), the
distributions over the maps (:func:`distribution_tables`, median [q1, q3];
:func:`full_distributions`, min to max beside the published value), the
ablations (:func:`ablation_tables`) and the claims map by map
(:func:`claims_table`). Every cell comes from a document
(:func:`offroad.paper.document.paper_document` or a saved one); :func:`stat`,
:func:`iqr` and :func:`pct` write a number as the tables do, for the
discussion to quote them alike.

>>> stat(1234.5, "search_nodes"), stat(0.125, "optimality_gap"), pct(-0.05)
('1,234.5', '+12.5%', '−5.0%')
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from offroad.paper.document import (
    aggregates_by_row,
    claim_metric,
    claim_numbers,
    claims_by_id,
    map_ratios,
    map_sizes,
    same_as_ta_astar,
)
from offroad.paper.published import PUBLISHED
from offroad.paper.rows import ABLATIONS, label
from offroad.paper.stats import METRICS

__all__ = [
    "ablation_tables",
    "claims_table",
    "distribution_tables",
    "full_distributions",
    "full_table",
    "iqr",
    "pct",
    "published_table",
    "stat",
]

# ---------------------------------------------------------------- numbers


def _f(v: Any, digits: int = 2) -> str:
    if v is None:
        return "–"
    if isinstance(v, bool):
        return "yes" if v else "**no**"
    if isinstance(v, int):
        return f"{v:,}"
    if not math.isfinite(v):
        return "∞"
    return f"{v:,.{digits}f}"


def _pm(mean: float | None, std: float | None) -> str:
    return f"{_f(mean, 3)} ± {_f(std, 3)}"


def pct(x: float) -> str:
    return f"{x:+.1%}".replace("-", "−")


def _frac(k: int, n: int) -> str:
    return f"{k}/{n} ({k / n:.0%})"


_DIGITS = {
    "search_nodes": 0,
    "time_ms_median": 3,
    "path_length_m": 1,
    "path_length_3d_m": 1,
    "max_slope_percent": 1,
    "max_steering_deg": 1,
    "cost_j": 1,
    "max_curvature": 3,
}


def stat(v: float, key: str) -> str:
    """One statistic of metric `key` as the tables show it."""
    if key == "optimality_gap":
        return pct(v)
    digits = _DIGITS.get(key, 2)
    if digits == 0 and not float(v).is_integer():
        digits = 1  # the median of an even number of counts
    return f"{v:,.{digits}f}"


def iqr(s: dict[str, Any], key: str) -> str:
    return f"{stat(s['median'], key)} [{stat(s['q1'], key)}, {stat(s['q3'], key)}]"


# ---------------------------------------------------------------- the first seed


def published_table(
    rows: Sequence[dict[str, Any]], planners: Sequence[str], cols: Sequence[str]
) -> list[str]:
    """A paper-vs-ours table; `cols` among time, slope, steering, nodes, length."""
    head = {
        "time": "time (ms)",
        "slope": "max slope (%)",
        "steering": "max steering (°)",
        "nodes": "search nodes",
        "length": "length (m)",
    }
    out = [
        "| map (m) | algorithm | " + " | ".join(f"{head[c]} paper | ours" for c in cols) + " |",
        "|---|---|" + "---:|---:|" * len(cols),
    ]
    for r in rows:
        if r["planner"] not in planners:
            continue
        pub = PUBLISHED.get((r["map_size_m"], r["planner"]))
        cells = []
        for c in cols:
            if c == "time":
                cells += [
                    _pm(pub[0], pub[1]) if pub else "–",
                    _pm(r["time_ms_mean"], r["time_ms_std"]),
                ]
            elif c == "slope":
                cells += [_f(pub[2] if pub else None), _f(r["max_slope_percent"])]
            elif c == "steering":
                cells += [_f(pub[3] if pub else None), _f(r["max_steering_deg"])]
            elif c == "nodes":
                cells += [_f(pub[4] if pub else None), _f(r["search_nodes"])]
            else:
                cells += [_f(pub[5] if pub else None), _f(r["path_length_m"])]
        out.append(
            f"| {r['map_size_m']} × {r['map_size_m']} | {r['label']} | " + " | ".join(cells) + " |"
        )
    return out


def full_table(rows: Sequence[dict[str, Any]]) -> list[str]:
    out = [
        "| map (m) | planner | time (ms) | nodes | length 2D / 3D (m) | max slope (%) "
        "| max turn (°) "
        "| wheel steering (°) | κ max (1/m) | J | gap to optimal | min clearance (m) | feasible |",
        "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|:---:|",
    ]
    for r in rows:
        kappa = r["max_curvature"]
        out.append(
            f"| {r['map_size_m']} | {r['planner']} | {_pm(r['time_ms_mean'], r['time_ms_std'])} "
            f"| {_f(r['search_nodes'])} | {_f(r['path_length_m'])} / {_f(r['path_length_3d_m'])} "
            f"| {_f(r['max_slope_percent'])} | {_f(r['max_turn_deg'], 1)} "
            f"| {_f(r['front_wheel_steering_deg'], 1)} "
            f"| {'∞' if kappa is None else _f(kappa, 3)} | {_f(r['cost_j'], 1)} "
            f"| {pct(r['optimality_gap'])} "
            f"| {_f(r['min_clearance_m'])} | {_f(r['feasible'])} |"
        )
    return out


# ---------------------------------------------------------------- many maps


def distribution_tables(doc: dict[str, Any], names: Sequence[str]) -> list[str]:
    """Per map size: each row of `names` with median [q1, q3] of every metric."""
    agg = aggregates_by_row(doc)
    out = []
    for size in map_sizes(doc):
        present = [n for n in names if (size, n) in agg]
        if not present:
            continue
        out += [
            f"**{size} m × {size} m** ({agg[(size, present[0])]['maps']} maps)",
            "",
            "| algorithm | " + " | ".join(m.heading for m in METRICS) + " | feasible |",
            "|---|" + "---:|" * len(METRICS) + ":---:|",
        ]
        for n in present:
            a = agg[(size, n)]
            cells = [iqr(a["metrics"][m.key], m.key) for m in METRICS]
            feasible = f"{a['feasible_maps']}/{a['maps']}" if a["smoothed"] else "–"
            out.append(f"| {a['label']} | " + " | ".join(cells) + f" | {feasible} |")
        out.append("")
    return out


_PUBLISHED_INDEX = {
    "time_ms_median": 0,
    "max_slope_percent": 2,
    "max_steering_deg": 3,
    "search_nodes": 4,
    "path_length_m": 5,
}


def full_distributions(doc: dict[str, Any]) -> list[str]:
    """One table per metric: min, q1, median, q3, max of every row at every size,
    with the published value where the paper has one."""
    out = []
    for m in METRICS:
        idx = _PUBLISHED_INDEX.get(m.key)
        out += [
            f"### {m.heading}",
            "",
            "| map (m) | algorithm | min | q1 | median | q3 | max |"
            + (" paper |" if idx is not None else ""),
            "|---|---|---:|---:|---:|---:|---:|" + ("---:|" if idx is not None else ""),
        ]
        for a in doc["aggregates"]:
            s = a["metrics"][m.key]
            cells = [stat(s[k], m.key) for k in ("min", "q1", "median", "q3", "max")]
            line = f"| {a['map_size_m']} | {a['label']} | " + " | ".join(cells) + " |"
            if idx is not None:
                pub = PUBLISHED.get((a["map_size_m"], a["planner"]))
                value = None if pub is None else pub[idx]
                line += f" {'–' if value is None else stat(float(value), m.key)} |"
            out.append(line)
        out.append("")
    return out


def ablation_tables(doc: dict[str, Any]) -> list[str]:
    names = ["ta-bvns", *ABLATIONS, "ta-astar"]
    out = distribution_tables(doc, names)
    head = "| map (m) | " + " | ".join(label(n) for n in ABLATIONS) + " |"
    out += [
        "Search nodes with the mechanism switched off, relative to TA-BVNS-A* on the same map "
        "(median [q1, q3] over the maps of the ratio; above ×1 the mechanism saves nodes):",
        "",
        head,
        "|---|" + "---:|" * len(ABLATIONS),
    ]
    for size in map_sizes(doc):
        cells = []
        for n in ABLATIONS:
            xs = map_ratios(doc, size, n, "ta-bvns", "search_nodes")
            if xs:
                q1, med, q3 = np.quantile(xs, [0.25, 0.5, 0.75])
                cells.append(f"×{med:.2f} [×{q1:.2f}, ×{q3:.2f}]")
            else:
                cells.append("–")
        out.append(f"| {size} | " + " | ".join(cells) + " |")
    checks = [
        f"{size} m: {'/'.join(map(str, same_as_ta_astar(doc, size)))}" for size in map_sizes(doc)
    ]
    out += [
        "",
        "With all three switched off TA-BVNS-A* is TA-A*'s search: identical nodes, cells and J "
        f"on {', '.join(checks)} maps.",
        "",
    ]
    return out


def _claim_cell(c: dict[str, Any]) -> str:
    text = _frac(c["holds"], c["maps"])
    if c["ratio"] is not None:
        text += f"; median {pct(c['ratio']['median'] - 1)}"
    elif c["value"] is not None:
        text += f"; median {stat(c['value']['median'], claim_metric(c['id']))}"
    return text


def claims_table(doc: dict[str, Any], kind: str) -> list[str]:
    sizes = map_sizes(doc)
    num = claim_numbers(doc)
    out = [
        "| # | claim | " + " | ".join(f"{s} m" for s in sizes) + " | first map |",
        "|---|---|" + "---:|" * len(sizes) + "---|",
    ]
    notes = []
    for cid, cs in claims_by_id(doc).items():
        if cs[0]["kind"] != kind:
            continue
        by_size = {c["map_size_m"]: c for c in cs}
        first = ", ".join(
            f"{'holds' if c['first_seed_holds'] else '**fails**'} at {c['map_size_m']} m"
            for c in cs
        )
        out.append(
            f"| {num[cid]} | {cs[0]['statement']} | "
            + " | ".join(_claim_cell(by_size[s]) if s in by_size else "–" for s in sizes)
            + f" | {first} |"
        )
        reading = f" Tested as: {cs[0]['reading']}." if cs[0]["reading"] else ""
        notes.append(f"- {num[cid]}: {cs[0]['source']}.{reading}")
    return [*out, "", *notes]

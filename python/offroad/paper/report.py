"""The paper's results as documents: the versioned JSON document and
``paper-results.md`` (Tables 2-4 and the ablations as distributions over many
maps, each claim of the paper with the fraction of maps on which it holds, the
first seed's tables beside the published values, the discussion and the figures).

Nothing here measures: every number comes from the rows and metadata that
:func:`offroad.paper.measure.measure_paper` recorded (or that a saved
``paper-results.json`` holds: :func:`results_markdown` reads the document, so a
saved one gives the same page), and every sentence of the discussion, the
remark on the machine included, is written from them.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from offroad import _atomic
from offroad.paper.claims import CLAIMS, evaluate_claims
from offroad.paper.figures import FIGURES
from offroad.paper.measure import ABLATIONS, ALL_OFF, TABLE_ROWS, label
from offroad.paper.published import FILTERED, PUBLISHED, PUBLISHED_SIZES_M
from offroad.paper.stats import METRICS, aggregate

__all__ = [
    "FEW",
    "MOST",
    "PAPER_SCHEMA_VERSION",
    "dumps_document",
    "machine_remark",
    "paper_document",
    "results_markdown",
    "write_results_markdown",
]

#: The version of the `offroad.paper` document (paper.schema.json). 2.1 added the
#: per-map rows (`map_rows`), `aggregates`, `claims`, the rows' `seed`,
#: `base_planner`, `bidirectional`, `variable_neighbourhood`,
#: `exponential_weighting` and `time_ms_median`, and the metadata's `maps`,
#: `seeds` and `map_runs`.
PAPER_SCHEMA_VERSION = "2.1"

#: The discussion's words for a claim: it holds on "most" maps when it holds on at
#: least MOST of them at every size, "rarely" when on at most FEW of them at every size.
MOST = 0.75
FEW = 0.25


def _json_value(v: Any) -> Any:
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return v


def _clean(rows: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    return [{k: _json_value(v) for k, v in r.items()} for r in rows]


def paper_document(
    rows: Sequence[dict[str, Any]],
    meta: dict[str, Any],
    map_rows: Sequence[dict[str, Any]] | None = None,
) -> dict[str, Any]:
    """The versioned `offroad paper --json` document (schema `paper.schema.json`):
    the first seed's `rows`, every map's `map_rows` (default: `rows`), their
    `aggregates` (:func:`offroad.paper.stats.aggregate`) and the `claims`
    (:func:`offroad.paper.claims.evaluate_claims`). Non-finite numbers (an
    unbounded curvature at a corner) become null."""
    per_map = list(rows if map_rows is None else map_rows)
    limits = {k: float(v) for k, v in meta.get("vehicle", {}).items() if v is not None}
    return {
        "schema": "offroad.paper",
        "schema_version": PAPER_SCHEMA_VERSION,
        "meta": meta,
        "rows": _clean(rows),
        "map_rows": _clean(per_map),
        "aggregates": aggregate(per_map),
        "claims": evaluate_claims(per_map, limits),
    }


def dumps_document(doc: dict[str, Any]) -> str:
    """`doc` as strict JSON text (no NaN or Infinity), one list entry per line so
    the file of many maps stays readable and diffs line by line."""
    parts = []
    for key, value in doc.items():
        name = json.dumps(key)
        if isinstance(value, list):
            items = ",\n".join("  " + json.dumps(v, allow_nan=False) for v in value)
            parts.append(f" {name}: [\n{items}\n ]" if value else f" {name}: []")
        else:
            text = json.dumps(value, indent=1, allow_nan=False).replace("\n", "\n ")
            parts.append(f" {name}: {text}")
    return "{\n" + ",\n".join(parts) + "\n}\n"


def write_results_markdown(
    doc: dict[str, Any],
    path: str | os.PathLike[str],
    figures_dir: str | os.PathLike[str] | None = None,
) -> Path:
    """Writes `paper-results.md` for the document `doc` (:func:`paper_document`),
    linking the figures in `figures_dir` (default: beside it)."""
    target = Path(path)
    fig = Path(figures_dir) if figures_dir is not None else target.parent
    rel = os.path.relpath(fig, target.parent)
    prefix = "" if rel == "." else rel.replace(os.sep, "/") + "/"
    return _atomic.write_text(target, results_markdown(doc, prefix))


# ---------------------------------------------------------------- formatting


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


def _pct(x: float) -> str:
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


def _stat(v: float, key: str) -> str:
    """One statistic of metric `key` as the tables show it."""
    if key == "optimality_gap":
        return _pct(v)
    digits = _DIGITS.get(key, 2)
    if digits == 0 and not float(v).is_integer():
        digits = 1  # the median of an even number of counts
    return f"{v:,.{digits}f}"


def _iqr(s: dict[str, Any], key: str) -> str:
    return f"{_stat(s['median'], key)} [{_stat(s['q1'], key)}, {_stat(s['q3'], key)}]"


def _agg(doc: dict[str, Any]) -> dict[tuple[int, str], dict[str, Any]]:
    return {(a["map_size_m"], a["planner"]): a for a in doc["aggregates"]}


def _sizes(doc: dict[str, Any]) -> list[int]:
    return sorted({a["map_size_m"] for a in doc["aggregates"]})


# ---------------------------------------------------------------- the first seed


def _table(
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


def _full_table(rows: Sequence[dict[str, Any]]) -> list[str]:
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
            f"| {_pct(r['optimality_gap'])} "
            f"| {_f(r['min_clearance_m'])} | {_f(r['feasible'])} |"
        )
    return out


def _change(a: float, b: float) -> str:
    return _pct(b / a - 1)


def _ratio_text(rows: Sequence[dict[str, Any]], a: str, b: str, key: str) -> str:
    """The relative change of `key` from planner a to planner b on each map, ours."""
    parts = []
    for size in sorted({r["map_size_m"] for r in rows}):
        ra = next((r for r in rows if r["map_size_m"] == size and r["planner"] == a), None)
        rb = next((r for r in rows if r["map_size_m"] == size and r["planner"] == b), None)
        if ra and rb and ra[key]:
            parts.append(f"{size} m: {_change(ra[key], rb[key])}")
    return ", ".join(parts)


def _published_ratio(a: str, b: str, idx: int) -> str:
    """The relative change of column `idx` of :data:`PUBLISHED` from planner a to b."""
    parts = []
    for size in PUBLISHED_SIZES_M:
        va, vb = PUBLISHED[(size, a)][idx], PUBLISHED[(size, b)][idx]
        if va is not None and vb is not None:
            parts.append(f"{size} m: {_change(va, vb)}")
    return ", ".join(parts)


def _per_map(
    rows: Sequence[dict[str, Any]], planner: str, fmt: Callable[[dict[str, Any]], str]
) -> str:
    return ", ".join(f"{r['map_size_m']} m: {fmt(r)}" for r in rows if r["planner"] == planner)


def machine_remark(meta: dict[str, Any]) -> str:
    """What the run's metadata says about the machine and how busy it was: CPU, cores
    and the 1-minute load average before and after measuring, and what that means for
    the spread of the times. Metadata without a load (an older run, or an OS that
    reports none) says so.

    >>> import textwrap
    >>> meta = {"host": "vm", "cpu": "Xeon", "cpu_count": 2,
    ...         "load_avg_1m_start": 0.1, "load_avg_1m_end": 1.1}
    >>> print(textwrap.fill(machine_remark(meta), 80))
    Measured on host `vm` (Xeon, 2 cores); the 1-minute load average was 0.10 before
    measuring and 1.10 after (this run included): the machine was otherwise idle.
    """
    cores = meta.get("cpu_count")
    where = f"host `{meta.get('host', '?')}` ({meta.get('cpu', 'unknown CPU')}"
    where += f", {cores} cores)" if cores else ")"
    start, end = meta.get("load_avg_1m_start"), meta.get("load_avg_1m_end")
    if start is None:
        return (
            f"Measured on {where}; the run recorded no load average, so whether other "
            "work shared the machine is not known."
        )
    after = f" and {end:.2f} after (this run included)" if end is not None else ""
    load = f"the 1-minute load average was {start:.2f} before measuring{after}"
    # The load before measuring is other work alone: half a core or more of it
    # competes with the timed searches.
    if start < 0.5:
        return f"Measured on {where}; {load}: the machine was otherwise idle."
    share = f" of its {cores} cores" if cores else ""
    return (
        f"Measured on {where}; {load}: other work kept about {start:.1f}{share} busy, "
        "which can inflate the std of the slower searches."
    )


def _first_seed_discussion(
    rows: Sequence[dict[str, Any]], wheelbase: float, kmax: float, machine: str
) -> list[str]:
    """The bullets comparing the first seed's map with the published numbers, every
    number from `rows`; `machine` is the :func:`machine_remark` of the run."""
    filtered = [r for r in rows if r["planner"] == FILTERED]
    bad = [
        f"{r['map_size_m']} m ({r['violations']} failing samples)"
        for r in filtered
        if not r["feasible"]
    ]
    ratios = [
        PUBLISHED[(r["map_size_m"], r["planner"])][0] / r["time_ms_mean"]
        for r in rows
        if (r["map_size_m"], r["planner"]) in PUBLISHED and r["time_ms_mean"]
    ]
    speed = f"{min(ratios):,.0f}× to {max(ratios):,.0f}×" if ratios else "not comparable to"
    limit_deg = math.degrees(math.atan(wheelbase * kmax))
    turns = _per_map(rows, "ta-bvns", lambda r: f"{r['max_turn_deg']:.1f}°")
    steer = _per_map(rows, FILTERED, lambda r: f"{r['max_steering_deg']:.1f}°")
    feasible = (
        f"The smoothed path of this map is *not* feasible on {', '.join(bad)}: where no "
        "Bézier factor passes every check the segment is kept and the result says so (D12); "
        "the paper reports no such case."
        if bad
        else "Every smoothed path of this map passes every check (D12)."
    )
    return [
        "- **Search nodes.** TA-BVNS-A* against TA-A*: ours "
        f"{_ratio_text(rows, 'ta-astar', 'ta-bvns', 'search_nodes')}; the paper "
        f"{_published_ratio('ta-astar', 'ta-bvns', 4)}. TA-A* against 3D-A*: ours "
        f"{_ratio_text(rows, 'astar-3d', 'ta-astar', 'search_nodes')}; the paper "
        f"{_published_ratio('astar-3d', 'ta-astar', 4)}.",
        "- **Max slope.** TA-A* against 3D-A*: ours "
        f"{_ratio_text(rows, 'astar-3d', 'ta-astar', 'max_slope_percent')}; the paper "
        f"{_published_ratio('astar-3d', 'ta-astar', 2)}. TA-A* does not minimise the max "
        "slope; it pays slope through the D4 cost and the potential field, so it may cross a "
        "steeper cell to avoid a costlier surface or a hazard.",
        "- **Steering.** Raw grid paths turn sharply at corners, as in the paper (45° or 90° "
        f"there; our TA-BVNS-A* max turn {turns}, its 11/13-neighbourhood moves (D10) allow "
        f"other angles). After filtering and smoothing our front-wheel angle is {steer} "
        f"(paper: 33.68°, 31.36°, 32.60°). With L = {wheelbase:g} m a path within "
        f"κ_max = {kmax:g} 1/m needs at most atan(L·κ_max) = {limit_deg:.1f}°, so the paper's "
        "31–34° imply a longer wheelbase (the paper does not state it) or a smoothed "
        "curvature above its own 0.15 limit.",
        f"- **Feasibility.** {feasible}",
        "- **Time.** Absolute times are not comparable: our planners are Rust on the CPU below; "
        "the paper's implementation and machine are not stated. The paper's times are "
        f"{speed} ours on the rows both report. What can be compared is the ordering of the "
        f"planners on each map. {machine}",
    ]


# ---------------------------------------------------------------- many maps


def _distribution_tables(doc: dict[str, Any], names: Sequence[str]) -> list[str]:
    """Per map size: each row of `names` with median [q1, q3] of every metric."""
    agg = _agg(doc)
    out = []
    for size in _sizes(doc):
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
            cells = [_iqr(a["metrics"][m.key], m.key) for m in METRICS]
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


def _full_distributions(doc: dict[str, Any]) -> list[str]:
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
            cells = [_stat(s[k], m.key) for k in ("min", "q1", "median", "q3", "max")]
            line = f"| {a['map_size_m']} | {a['label']} | " + " | ".join(cells) + " |"
            if idx is not None:
                pub = PUBLISHED.get((a["map_size_m"], a["planner"]))
                value = None if pub is None else pub[idx]
                line += f" {'–' if value is None else _stat(float(value), m.key)} |"
            out.append(line)
        out.append("")
    return out


def _map_ratios(doc: dict[str, Any], size: int, num: str, den: str, key: str) -> list[float]:
    """Per map of `size`: row `num`'s `key` over row `den`'s."""
    by: dict[int, dict[str, dict[str, Any]]] = {}
    for r in doc["map_rows"]:
        if r["map_size_m"] == size:
            by.setdefault(r["seed"], {})[r["planner"]] = r
    return [
        float(m[num][key]) / float(m[den][key])
        for m in by.values()
        if num in m and den in m and m[den][key]
    ]


def _same_as_ta_astar(doc: dict[str, Any], size: int) -> tuple[int, int]:
    """On how many maps of `size` the all-off ablation is TA-A*: same nodes, cells, J."""
    by: dict[int, dict[str, dict[str, Any]]] = {}
    for r in doc["map_rows"]:
        if r["map_size_m"] == size:
            by.setdefault(r["seed"], {})[r["planner"]] = r
    pairs = [(m[ALL_OFF], m["ta-astar"]) for m in by.values() if ALL_OFF in m and "ta-astar" in m]
    same = sum(
        a["search_nodes"] == b["search_nodes"]
        and a["path_cells"] == b["path_cells"]
        and a["cost_j"] == b["cost_j"]
        for a, b in pairs
    )
    return same, len(pairs)


def _ablation_lines(doc: dict[str, Any]) -> list[str]:
    names = ["ta-bvns", *ABLATIONS, "ta-astar"]
    out = _distribution_tables(doc, names)
    head = "| map (m) | " + " | ".join(label(n) for n in ABLATIONS) + " |"
    out += [
        "Search nodes with the mechanism switched off, relative to TA-BVNS-A* on the same map "
        "(median [q1, q3] over the maps of the ratio; above ×1 the mechanism saves nodes):",
        "",
        head,
        "|---|" + "---:|" * len(ABLATIONS),
    ]
    for size in _sizes(doc):
        cells = []
        for n in ABLATIONS:
            xs = _map_ratios(doc, size, n, "ta-bvns", "search_nodes")
            if xs:
                q1, med, q3 = np.quantile(xs, [0.25, 0.5, 0.75])
                cells.append(f"×{med:.2f} [×{q1:.2f}, ×{q3:.2f}]")
            else:
                cells.append("–")
        out.append(f"| {size} | " + " | ".join(cells) + " |")
    checks = [
        f"{size} m: {'/'.join(map(str, _same_as_ta_astar(doc, size)))}" for size in _sizes(doc)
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
        text += f"; median {_pct(c['ratio']['median'] - 1)}"
    elif c["value"] is not None:
        text += f"; median {_stat(c['value']['median'], _metric(c['id']))}"
    return text


def _metric(claim_id: str) -> str:
    return next(k.metric for k in CLAIMS if k.id == claim_id)


def _by_claim(doc: dict[str, Any]) -> dict[str, list[dict[str, Any]]]:
    out: dict[str, list[dict[str, Any]]] = {}
    for c in doc["claims"]:
        out.setdefault(c["id"], []).append(c)
    return out


def _numbers(doc: dict[str, Any]) -> dict[str, str]:
    """A short number for each claim of the document: P1, P2, ... for the paper's,
    A1, ... for the ablation's, in the document's order."""
    out: dict[str, str] = {}
    count = {"paper": 0, "ablation": 0}
    for cid, cs in _by_claim(doc).items():
        kind = cs[0]["kind"]
        count[kind] += 1
        out[cid] = f"{'P' if kind == 'paper' else 'A'}{count[kind]}"
    return out


def _claims_table(doc: dict[str, Any], kind: str) -> list[str]:
    sizes = _sizes(doc)
    num = _numbers(doc)
    out = [
        "| # | claim | " + " | ".join(f"{s} m" for s in sizes) + " | first map |",
        "|---|---|" + "---:|" * len(sizes) + "---|",
    ]
    notes = []
    for cid, cs in _by_claim(doc).items():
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


def _claim_sentence(cs: Sequence[dict[str, Any]], number: str) -> str:
    parts = [f"{c['holds']}/{c['maps']} maps at {c['map_size_m']} m" for c in cs]
    text = f"{number} {cs[0]['statement']}: {', '.join(parts)}"
    if all(c["ratio"] is not None for c in cs):
        text += "; median change " + ", ".join(_pct(c["ratio"]["median"] - 1) for c in cs)
    elif all(c["value"] is not None for c in cs):
        key = _metric(cs[0]["id"])
        text += "; median " + ", ".join(_stat(c["value"]["median"], key) for c in cs)
    return text + "."


def _verdict_lines(doc: dict[str, Any], kind: str) -> list[str]:
    """The claims of `kind` sorted by the fractions they reached, one sentence each."""
    groups: dict[str, list[str]] = {"every": [], "most": [], "mixed": [], "rarely": []}
    num = _numbers(doc)
    for cid, cs in _by_claim(doc).items():
        if cs[0]["kind"] != kind:
            continue
        fr = [c["fraction"] for c in cs]
        if all(c["holds"] == c["maps"] for c in cs):
            key = "every"
        elif min(fr) >= MOST:
            key = "most"
        elif max(fr) <= FEW:
            key = "rarely"
        else:
            key = "mixed"
        groups[key].append(_claim_sentence(cs, num[cid]))
    titles = {
        "every": "Holds on every map",
        "most": f"Holds on most maps (at least {MOST:.0%} at every size)",
        "mixed": "Holds on some maps, fails on others",
        "rarely": f"Rarely or never holds (on at most {FEW:.0%} of the maps at every size)",
    }
    out = []
    for key, sentences in groups.items():
        out.append(f"- **{titles[key]}** ({len(sentences)}):" + ("" if sentences else " none."))
        out += [f"  - {s}" for s in sentences]
    return out


def _first_map_lines(doc: dict[str, Any]) -> list[str]:
    """Where the first seed's map (the paper's single map per size) gives the
    minority verdict of its size."""
    num = _numbers(doc)
    odd = [
        c
        for c in doc["claims"]
        if (c["first_seed_holds"] and c["fraction"] < 0.5)
        or (not c["first_seed_holds"] and c["fraction"] > 0.5)
    ]
    n = len(doc["claims"])
    seed = doc["meta"]["seed"]
    title = "The first map alone would mislead" if odd else "The first map agrees"
    text = (
        f"- **{title}.** On {len(odd)} of the {n} (claim, size) pairs the map of seed {seed} "
        "gives the verdict of the minority of the maps"
    )
    if not odd:
        return [text + "."]
    examples = [
        f"{num[c['id']]} at {c['map_size_m']} m ({'holds' if c['first_seed_holds'] else 'fails'}"
        f" there, holds on {c['holds']}/{c['maps']})"
        for c in odd
    ]
    return [text + ": " + "; ".join(examples) + "."]


#: The mechanism each single ablation switches off.
_MECHANISM = {
    "ta-bvns w/o bidirectional": "bidirectional search",
    "ta-bvns w/o variable neighbourhood": "variable neighbourhood",
    "ta-bvns w/o exponential weighting": "exponential weighting",
}


def _mechanism_lines(doc: dict[str, Any]) -> list[str]:
    """Which mechanism saves the most nodes at each size, from the per-map ratios."""
    sizes = _sizes(doc)
    singles = [n for n in ABLATIONS if n != ALL_OFF]
    parts = []
    for size in sizes:
        med = {}
        for n in singles:
            xs = _map_ratios(doc, size, n, "ta-bvns", "search_nodes")
            if xs:
                med[n] = float(np.median(xs))
        if not med:
            continue
        best = max(med, key=lambda n: med[n])
        each = ", ".join(f"{_MECHANISM[n]} ×{v:.2f}" for n, v in med.items())
        parts.append(f"{size} m: {each} (largest: {_MECHANISM[best]})")
    if not parts:
        return []
    return [
        "- **Which mechanism saves nodes.** Median over the maps of TA-BVNS-A*'s node count "
        "with one mechanism switched off relative to all three on (above ×1: the mechanism "
        "saves nodes): " + "; ".join(parts) + "."
    ]


def _tradeoff_lines(doc: dict[str, Any]) -> list[str]:
    agg = _agg(doc)
    parts = []
    for size in _sizes(doc):
        bvns, ta = agg.get((size, "ta-bvns")), agg.get((size, "ta-astar"))
        if bvns is None or ta is None:
            continue
        g, h = bvns["metrics"]["optimality_gap"], ta["metrics"]["optimality_gap"]
        parts.append(
            f"{size} m: TA-BVNS-A* {_iqr(g, 'optimality_gap')}, TA-A* {_iqr(h, 'optimality_gap')}"
        )
    if not parts:
        return []
    return [
        "- **What the efficiency costs.** J above the exact optimum on the same cost, median "
        "[q1, q3] over the maps: " + "; ".join(parts) + ". The paper reports lengths only; this "
        "is the trade-off it names in Sec. 4.2, measured."
    ]


def _noise_lines(doc: dict[str, Any]) -> list[str]:
    """How much one row's timed runs on one map spread (the std over the mean), against
    which the time claims' differences are to be read."""
    parts = []
    for size in _sizes(doc):
        cv = [
            r["time_ms_std"] / r["time_ms_mean"]
            for r in doc["map_rows"]
            if r["map_size_m"] == size
            and r["runs"] > 1
            and r["smoother"] is None
            and r["time_ms_mean"]
            and r["time_ms_std"] is not None
        ]
        if cv:
            parts.append(f"{float(np.median(cv)):.0%} at {size} m")
    if not parts:
        return ["- **Time.** Every map was timed once, so the spread of its runs is not known."]
    return [
        "- **Time.** The time claims compare per-map medians of the timed runs; within one "
        "map the runs of one search spread by a median coefficient of variation (std / mean) "
        f"of {', '.join(parts)}, so a time difference of that order is within the noise of "
        "this machine."
    ]


def _protocol(doc: dict[str, Any]) -> str:
    meta = doc["meta"]
    maps = meta.get("maps", 1)
    seeds = meta.get("seeds", [meta["seed"]])
    runs = meta.get("map_runs", {})
    per = ", ".join(f"{n} at {s} m" for s, n in runs.items())
    return (
        f"Each size has {maps} maps, seeds {seeds[0]}–{seeds[-1]} of `offroad.scenarios.paper`. "
        f"On the first seed's map every row is timed {meta['runs']} times (the paper's protocol, "
        "the tables against the published values below); every other map's rows are timed "
        f"{per} times. A map's time is the median of its runs; the distributions "
        "are of the per-map values, as median [lower quartile, upper quartile] (numpy's "
        "linear quantiles; min and max in the full tables)."
    )


def results_markdown(doc: dict[str, Any], figure_prefix: str = "") -> str:
    """The text of `paper-results.md` for the document `doc` (:func:`paper_document`,
    or a saved ``paper-results.json``; see :func:`write_results_markdown`)."""
    meta, rows = doc["meta"], doc["rows"]
    v = meta.get("vehicle", {})
    wheelbase = float(v.get("wheelbase_m", 2.8))
    kmax = float(v.get("max_curvature_per_m", 0.15))
    runs = meta.get("map_runs", {})
    map_runs = ",".join(f"{s}:{n}" for s, n in runs.items())
    lines = [
        "# The paper's Tables 2-4 and Figures 5-12 on many maps",
        "",
        f"Generated by `offroad paper --maps {meta.get('maps', 1)} --runs {meta['runs']}"
        + (f" --map-runs {map_runs}" if map_runs else "")
        + f"` on {meta['date_utc']} "
        f"(commit `{meta.get('git_commit')}`, host `{meta['host']}`, CPU {meta['cpu']}, "
        f"{meta.get('cpu_count')} cores). "
        f"Raw rows: `{figure_prefix}paper-results.json` "
        f"(schema `offroad.paper` {doc['schema_version']}).",
        "",
        "The maps are those of `offroad.scenarios.paper` (D14): the paper does not publish its "
        "maps, so ours are built to its description (1 m cells, start (5, 5), goal (N−5, N−5), "
        "hills, a lake, tree blocks, rough patches, Table 1 surfaces) but are *not* its maps. "
        "One map per size proves little, so each claim of the paper is tested on every map and "
        "stated with the fraction of the maps on which it holds. " + _protocol(doc),
        "",
        "For raw grid paths *max steering* is the paper's reading, the largest turn angle at a "
        "grid corner (45° or 90°); for the filtered row it is the front-wheel angle "
        f"atan(L·κ_max) with L = {wheelbase:g} m (D13). J is the terrain cost the planners "
        "minimise; the *J gap* is J / J_optimal − 1 against the exact optimal planner on the "
        "same map. A raw row is *feasible* when its discrete curvature stays within "
        f"κ_max = {kmax:g} 1/m; the filtered row when every smoothed sample passes the "
        "curvature, clearance, cost and collision checks (D12).",
        "",
        "## The paper's claims, map by map",
        "",
        "Each cell: on how many maps the claim holds, and the median over the maps of the "
        "relative change it compares (subject against reference) or of the bounded value.",
        "",
        *_claims_table(doc, "paper"),
        "",
        "## Ablation: each mechanism of TA-BVNS-A* switched off",
        "",
        "TA-BVNS-A* with `bidirectional=False`, `variable_neighbourhood=False` or "
        "`exponential_weighting=False` (PlanOptions), and with all three off, on the same maps. "
        "Sec. 7.3 credits each mechanism with part of the gain; the claims read so:",
        "",
        *_claims_table(doc, "ablation"),
        "",
        *_ablation_lines(doc),
        "## Tables 2-4 over the maps",
        "",
        "Median [lower quartile, upper quartile] over the maps of each size; *feasible* counts "
        "the maps.",
        "",
        *_distribution_tables(doc, TABLE_ROWS),
        "## What holds and what does not",
        "",
        *_verdict_lines(doc, "paper"),
        "",
        "The ablation claims:",
        "",
        *_verdict_lines(doc, "ablation"),
        "",
        *_first_map_lines(doc),
        *_mechanism_lines(doc),
        *_tradeoff_lines(doc),
        *_noise_lines(doc),
        "",
        "## The first map against the published tables",
        "",
        f"Seed {meta['seed']}, the map the figures show. The **paper** columns are the "
        "published values copied from Tables 2, 3 and 4 of Zhang et al., *Terrain-Adaptive "
        "Global Path Planning Method Based on Bidirectional Variable Neighborhood Search A\\**, "
        f"Sec. 7. Time is the mean ± sample std over {meta['runs']} runs (D15) of the core's "
        "search timer (the filtered row adds node filtering and smoothing); terrain layers are "
        "built once per map and not included. Nodes, lengths and costs are exact and were "
        "checked identical in every run. Equal numbers are not expected; the comparison is of "
        "trends.",
        "",
        "### Table 2: 3D-A* and TA-A*",
        "",
        *_table(rows, ("astar-3d", "ta-astar"), ("time", "slope", "nodes", "length")),
        "",
        "### Table 3: TA-A* and TA-BVNS-A*",
        "",
        *_table(rows, ("ta-astar", "ta-bvns"), ("time", "nodes", "length")),
        "",
        "### Table 4: with TA-BVNS-A* (Filtered)",
        "",
        *_table(
            rows,
            ("astar-3d", "ta-astar", "ta-bvns", FILTERED),
            ("time", "steering", "nodes", "length"),
        ),
        "",
        "### Every row, every metric",
        "",
        *_full_table(rows),
        "",
        "### Where this map agrees with the paper and where it differs",
        "",
        *_first_seed_discussion(rows, wheelbase, kmax, machine_remark(meta)),
        "",
        "## Full distributions over the maps",
        "",
        *_full_distributions(doc),
        "## Figures (the first map)",
        "",
        *[f"- [{cap}]({figure_prefix}{name})" for name, cap in FIGURES],
        "",
        *[f"![{cap}]({figure_prefix}{name})" for name, cap in FIGURES],
        "",
    ]
    return "\n".join(lines)

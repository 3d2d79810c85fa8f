"""The discussion of ``paper-results.md``: every sentence written from the numbers.

The first seed's map against the published values
(:func:`first_seed_discussion`), each claim sorted by the fraction of maps on
which it holds (:func:`verdict_lines`, with :data:`MOST` and :data:`FEW`), where
the first map alone would mislead (:func:`first_map_lines`), which mechanism
saves nodes (:func:`mechanism_lines`), what the efficiency costs
(:func:`tradeoff_lines`), how much the timed runs spread (:func:`noise_lines`)
and what the metadata says about the machine (:func:`machine_remark`). Nothing
here is fixed text about the results: the numbers come from a document
(:func:`offroad.paper.document.paper_document` or a saved one), written as the
tables write them (:mod:`offroad.paper.tables`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from offroad.paper.document import (
    aggregates_by_row,
    claim_metric,
    claim_numbers,
    claims_by_id,
    map_ratios,
    map_sizes,
)
from offroad.paper.published import FILTERED, PUBLISHED, PUBLISHED_SIZES_M
from offroad.paper.rows import ABLATIONS, ALL_OFF
from offroad.paper.tables import iqr, pct, stat

__all__ = [
    "FEW",
    "MOST",
    "first_map_lines",
    "first_seed_discussion",
    "machine_remark",
    "mechanism_lines",
    "noise_lines",
    "tradeoff_lines",
    "verdict_lines",
]

#: The discussion's words for a claim: it holds on "most" maps when it holds on at
#: least MOST of them at every size, "rarely" when on at most FEW of them at every size.
MOST = 0.75
FEW = 0.25


# ---------------------------------------------------------------- the first seed


def _change(a: float, b: float) -> str:
    return pct(b / a - 1)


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


def first_seed_discussion(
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


def _claim_sentence(cs: Sequence[dict[str, Any]], number: str) -> str:
    parts = [f"{c['holds']}/{c['maps']} maps at {c['map_size_m']} m" for c in cs]
    text = f"{number} {cs[0]['statement']}: {', '.join(parts)}"
    if all(c["ratio"] is not None for c in cs):
        text += "; median change " + ", ".join(pct(c["ratio"]["median"] - 1) for c in cs)
    elif all(c["value"] is not None for c in cs):
        key = claim_metric(cs[0]["id"])
        text += "; median " + ", ".join(stat(c["value"]["median"], key) for c in cs)
    return text + "."


def verdict_lines(doc: dict[str, Any], kind: str) -> list[str]:
    """The claims of `kind` sorted by the fractions they reached, one sentence each."""
    groups: dict[str, list[str]] = {"every": [], "most": [], "mixed": [], "rarely": []}
    num = claim_numbers(doc)
    for cid, cs in claims_by_id(doc).items():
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


def first_map_lines(doc: dict[str, Any]) -> list[str]:
    """Where the first seed's map (the paper's single map per size) gives the
    minority verdict of its size."""
    num = claim_numbers(doc)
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


def mechanism_lines(doc: dict[str, Any]) -> list[str]:
    """Which mechanism saves the most nodes at each size, from the per-map ratios."""
    sizes = map_sizes(doc)
    singles = [n for n in ABLATIONS if n != ALL_OFF]
    parts = []
    for size in sizes:
        med = {}
        for n in singles:
            xs = map_ratios(doc, size, n, "ta-bvns", "search_nodes")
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


def tradeoff_lines(doc: dict[str, Any]) -> list[str]:
    agg = aggregates_by_row(doc)
    parts = []
    for size in map_sizes(doc):
        bvns, ta = agg.get((size, "ta-bvns")), agg.get((size, "ta-astar"))
        if bvns is None or ta is None:
            continue
        g, h = bvns["metrics"]["optimality_gap"], ta["metrics"]["optimality_gap"]
        parts.append(
            f"{size} m: TA-BVNS-A* {iqr(g, 'optimality_gap')}, TA-A* {iqr(h, 'optimality_gap')}"
        )
    if not parts:
        return []
    return [
        "- **What the efficiency costs.** J above the exact optimum on the same cost, median "
        "[q1, q3] over the maps: " + "; ".join(parts) + ". The paper reports lengths only; this "
        "is the trade-off it names in Sec. 4.2, measured."
    ]


def noise_lines(doc: dict[str, Any]) -> list[str]:
    """How much one row's timed runs on one map spread (the std over the mean), against
    which the time claims' differences are to be read."""
    parts = []
    for size in map_sizes(doc):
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

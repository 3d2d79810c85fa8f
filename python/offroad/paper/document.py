"""The paper's results as one versioned JSON document (schema ``paper.schema.json``),
and the lookups into it that the page's tables and discussion share.

:func:`paper_document` builds the document from the rows and metadata that
:func:`offroad.paper.measure.measure_paper` recorded: the first seed's rows,
every map's rows, their aggregates (:func:`offroad.paper.stats.aggregate`) and
the claims (:func:`offroad.paper.claims.evaluate_claims`). :func:`dumps_document`
writes it as strict JSON. The lookups below read a document, built here or
loaded from a saved ``paper-results.json``, so a saved one gives the same page.

>>> doc = {"aggregates": [{"map_size_m": 100, "planner": "a"}, {"map_size_m": 50, "planner": "a"}]}
>>> map_sizes(doc), sorted(aggregates_by_row(doc))
([50, 100], [(50, 'a'), (100, 'a')])
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from typing import Any

from offroad.paper.claims import CLAIMS, evaluate_claims
from offroad.paper.rows import ALL_OFF
from offroad.paper.stats import aggregate

__all__ = [
    "PAPER_SCHEMA_VERSION",
    "aggregates_by_row",
    "claim_metric",
    "claim_numbers",
    "claims_by_id",
    "dumps_document",
    "map_ratios",
    "map_sizes",
    "paper_document",
    "same_as_ta_astar",
]

#: The version of the `offroad.paper` document (paper.schema.json). 2.1 added the
#: per-map rows (`map_rows`), `aggregates`, `claims`, the rows' `seed`,
#: `base_planner`, `bidirectional`, `variable_neighbourhood`,
#: `exponential_weighting` and `time_ms_median`, and the metadata's `maps`,
#: `seeds` and `map_runs`.
PAPER_SCHEMA_VERSION = "2.1"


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


# ---------------------------------------------------------------- lookups


def aggregates_by_row(doc: dict[str, Any]) -> dict[tuple[int, str], dict[str, Any]]:
    """The aggregates of `doc` by (map size, row)."""
    return {(a["map_size_m"], a["planner"]): a for a in doc["aggregates"]}


def map_sizes(doc: dict[str, Any]) -> list[int]:
    """The map sizes of `doc`, ascending."""
    return sorted({a["map_size_m"] for a in doc["aggregates"]})


def _maps_of(doc: dict[str, Any], size: int) -> dict[int, dict[str, dict[str, Any]]]:
    by: dict[int, dict[str, dict[str, Any]]] = {}
    for r in doc["map_rows"]:
        if r["map_size_m"] == size:
            by.setdefault(r["seed"], {})[r["planner"]] = r
    return by


def map_ratios(doc: dict[str, Any], size: int, num: str, den: str, key: str) -> list[float]:
    """Per map of `size`: row `num`'s `key` over row `den`'s."""
    return [
        float(m[num][key]) / float(m[den][key])
        for m in _maps_of(doc, size).values()
        if num in m and den in m and m[den][key]
    ]


def same_as_ta_astar(doc: dict[str, Any], size: int) -> tuple[int, int]:
    """On how many maps of `size` the all-off ablation is TA-A*: same nodes, cells, J."""
    by = _maps_of(doc, size)
    pairs = [(m[ALL_OFF], m["ta-astar"]) for m in by.values() if ALL_OFF in m and "ta-astar" in m]
    same = sum(
        a["search_nodes"] == b["search_nodes"]
        and a["path_cells"] == b["path_cells"]
        and a["cost_j"] == b["cost_j"]
        for a, b in pairs
    )
    return same, len(pairs)


def claim_metric(claim_id: str) -> str:
    """The metric the claim `claim_id` of :data:`offroad.paper.claims.CLAIMS` compares."""
    return next(k.metric for k in CLAIMS if k.id == claim_id)


def claims_by_id(doc: dict[str, Any]) -> dict[str, list[dict[str, Any]]]:
    """The claims of `doc` by id (one entry per map size), in the document's order."""
    out: dict[str, list[dict[str, Any]]] = {}
    for c in doc["claims"]:
        out.setdefault(c["id"], []).append(c)
    return out


def claim_numbers(doc: dict[str, Any]) -> dict[str, str]:
    """A short number for each claim of the document: P1, P2, ... for the paper's,
    A1, ... for the ablation's, in the document's order."""
    out: dict[str, str] = {}
    count = {"paper": 0, "ablation": 0}
    for cid, cs in claims_by_id(doc).items():
        kind = cs[0]["kind"]
        count[kind] += 1
        out[cid] = f"{'P' if kind == 'paper' else 'A'}{count[kind]}"
    return out

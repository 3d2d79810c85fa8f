"""Distributions over maps: the per-map rows of :func:`offroad.paper.measure.measure_paper`
summarised per map size and row (Tables 2-4 and the ablations over many maps).

A :class:`Summary` is the minimum, the quartiles, the median and the maximum of
one metric over the maps, with numpy's default ("linear", Hyndman-Fan type 7)
quantiles: the q-quantile of n sorted values ``x[0..n-1]`` is read at position
``h = (n - 1)·q``, ``x[⌊h⌋] + (h - ⌊h⌋)·(x[⌊h⌋ + 1] - x[⌊h⌋])``.

>>> s = summarize([4.0, 1.0, 3.0, 2.0])
>>> (s.min, s.q1, s.median, s.q3, s.max)
(1.0, 1.75, 2.5, 3.25, 4.0)
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from offroad.errors import InvalidInputError

__all__ = ["METRICS", "Metric", "Summary", "aggregate", "group_rows", "summarize"]


@dataclass(frozen=True)
class Metric:
    """A row key summarised over the maps, its column heading, and whether it is a
    fraction shown as a percentage."""

    key: str
    heading: str
    percent: bool = False


#: The metrics of the distribution tables: Tables 2-4's columns, the 3D length and
#: the gap to the exact optimum. A map's time is the median of its timed runs.
METRICS: tuple[Metric, ...] = (
    Metric("search_nodes", "search nodes"),
    Metric("time_ms_median", "time (ms)"),
    Metric("path_length_m", "length 2D (m)"),
    Metric("path_length_3d_m", "length 3D (m)"),
    Metric("max_slope_percent", "max slope (%)"),
    Metric("max_steering_deg", "max steering (°)"),
    Metric("cost_j", "J"),
    Metric("optimality_gap", "J gap to optimal", percent=True),
)


@dataclass(frozen=True)
class Summary:
    """Minimum, lower quartile, median, upper quartile and maximum of `n` values."""

    n: int
    min: float
    q1: float
    median: float
    q3: float
    max: float

    def as_dict(self) -> dict[str, Any]:
        """The summary as plain numbers (the JSON `aggregates` entries)."""
        return asdict(self)


def summarize(values: Sequence[float]) -> Summary:
    """The :class:`Summary` of finite `values` (at least one)."""
    a = np.asarray(values, dtype=np.float64)
    if a.ndim != 1 or a.size == 0:
        raise InvalidInputError(f"summarize needs a non-empty list of numbers, got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise InvalidInputError("summarize needs finite values")
    q1, med, q3 = (float(v) for v in np.quantile(a, [0.25, 0.5, 0.75], method="linear"))
    return Summary(int(a.size), float(a.min()), q1, med, q3, float(a.max()))


def group_rows(
    rows: Sequence[dict[str, Any]],
) -> dict[tuple[int, str], list[dict[str, Any]]]:
    """The rows of each (map size, row name), sizes ascending and row names in the
    order they first appear; within a group the rows keep their order."""
    sizes = sorted({int(r["map_size_m"]) for r in rows})
    names = list(dict.fromkeys(r["planner"] for r in rows))
    out: dict[tuple[int, str], list[dict[str, Any]]] = {}
    for size in sizes:
        for name in names:
            group = [r for r in rows if r["map_size_m"] == size and r["planner"] == name]
            if group:
                out[(size, name)] = group
    return out


def aggregate(
    rows: Sequence[dict[str, Any]], metrics: Sequence[Metric] = METRICS
) -> list[dict[str, Any]]:
    """One entry per (map size, row name) of `rows` (per-map rows): the maps and
    seeds it covers, on how many maps the path is feasible, and the
    :class:`Summary` of each metric over those maps; `smoothed` says the row is a
    smoothed path (its `feasible` is every check of D12, a raw row's only the
    discrete curvature)."""
    out = []
    for (size, name), group in group_rows(rows).items():
        seeds = [int(r["seed"]) for r in group]
        if len(set(seeds)) != len(seeds):
            raise InvalidInputError(f"{size} m {name}: a seed appears twice in the rows")
        out.append(
            {
                "map_size_m": size,
                "planner": name,
                "label": group[0]["label"],
                "maps": len(group),
                "seeds": seeds,
                "smoothed": group[0].get("smoother") is not None,
                "feasible_maps": sum(bool(r["feasible"]) for r in group),
                "metrics": {m.key: summarize([r[m.key] for r in group]).as_dict() for m in metrics},
            }
        )
    return out

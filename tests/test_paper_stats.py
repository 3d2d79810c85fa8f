"""offroad.paper.stats: quantile summaries and per-(size, row) aggregates, pinned on
hand-made rows."""

from __future__ import annotations

import numpy as np
import pytest
from offroad import InvalidInputError, paper
from offroad.paper.stats import Metric, aggregate, group_rows, summarize

NODES = (Metric("search_nodes", "search nodes"),)


def test_summary_of_four_values_by_hand():
    # Sorted 1, 2, 3, 4: q at h = 3q; q1 at h = 0.75 -> 1 + 0.75, q3 at h = 2.25 -> 3 + 0.25.
    s = summarize([4.0, 1.0, 3.0, 2.0])
    assert (s.n, s.min, s.q1, s.median, s.q3, s.max) == (4, 1.0, 1.75, 2.5, 3.25, 4.0)


def test_summary_of_odd_and_single_values_by_hand():
    s = summarize([5, 1, 3])  # h = 0.5, 1, 1.5 on 1, 3, 5
    assert (s.min, s.q1, s.median, s.q3, s.max) == (1.0, 2.0, 3.0, 4.0, 5.0)
    s = summarize([7.5])
    assert (s.n, s.min, s.q1, s.median, s.q3, s.max) == (1, 7.5, 7.5, 7.5, 7.5, 7.5)
    s = summarize([0, 0, 0, 10, 100])  # h = 1, 2, 3 -> the values themselves
    assert (s.q1, s.median, s.q3) == (0.0, 0.0, 10.0)


def test_summary_as_dict_has_the_schema_keys():
    assert summarize([1, 2]).as_dict() == {
        "n": 2,
        "min": 1.0,
        "q1": 1.25,
        "median": 1.5,
        "q3": 1.75,
        "max": 2.0,
    }


@pytest.mark.parametrize("bad", [[], [1.0, float("nan")], [float("inf")], [[1.0, 2.0]]])
def test_summary_refuses_empty_or_non_finite(bad):
    with pytest.raises(InvalidInputError):
        summarize(bad)


def _row(size, seed, planner, nodes, feasible=False, smoother=None):
    return {
        "map_size_m": size,
        "seed": seed,
        "planner": planner,
        "label": planner.upper(),
        "search_nodes": nodes,
        "feasible": feasible,
        "smoother": smoother,
    }


def test_aggregate_by_hand():
    rows = [
        _row(100, 0, "a", 1),
        _row(50, 0, "a", 30),
        _row(50, 0, "b", 7, feasible=True, smoother="bezier"),
        _row(50, 1, "a", 10),
        _row(50, 1, "b", 9, feasible=False, smoother="bezier"),
        _row(50, 2, "a", 20),
        _row(100, 1, "a", 4),
    ]
    agg = aggregate(rows, NODES)
    assert [(a["map_size_m"], a["planner"]) for a in agg] == [(50, "a"), (50, "b"), (100, "a")]
    a50, b50, a100 = agg
    assert a50["maps"] == 3 and a50["seeds"] == [0, 1, 2] and a50["label"] == "A"
    assert a50["metrics"]["search_nodes"] == {
        "n": 3,
        "min": 10.0,
        "q1": 15.0,
        "median": 20.0,
        "q3": 25.0,
        "max": 30.0,
    }
    assert (a50["smoothed"], a50["feasible_maps"]) == (False, 0)
    assert (b50["smoothed"], b50["feasible_maps"], b50["maps"]) == (True, 1, 2)
    assert b50["metrics"]["search_nodes"]["median"] == 8.0
    assert a100["metrics"]["search_nodes"] == {
        "n": 2,
        "min": 1.0,
        "q1": 1.75,
        "median": 2.5,
        "q3": 3.25,
        "max": 4.0,
    }


def test_aggregate_refuses_a_seed_twice():
    with pytest.raises(InvalidInputError, match="seed appears twice"):
        aggregate([_row(50, 3, "a", 1), _row(50, 3, "a", 2)], NODES)


def test_group_rows_orders_sizes_and_keeps_row_order():
    rows = [_row(200, 0, "x", 1), _row(50, 0, "y", 2), _row(50, 0, "x", 3)]
    assert list(group_rows(rows)) == [(50, "x"), (50, "y"), (200, "x")]


def test_aggregates_of_a_run_match_numpy_on_its_rows():
    res = paper.measure_paper(maps=2, runs=1, map_runs=1, sizes=(50,))
    doc = paper.paper_document(res.rows, res.meta, res.map_rows)
    for a in doc["aggregates"]:
        group = [r for r in res.map_rows if r["planner"] == a["planner"]]
        for m in paper.METRICS:
            xs = np.array([r[m.key] for r in group], dtype=float)
            s = a["metrics"][m.key]
            assert s["n"] == len(xs) == 2
            assert s["min"] == xs.min() and s["max"] == xs.max()
            assert s["median"] == pytest.approx((xs[0] + xs[1]) / 2, rel=1e-12, abs=1e-15)
            assert s["q1"] == pytest.approx(xs.min() + 0.25 * (xs.max() - xs.min()), abs=1e-12)

"""offroad.paper: rows, determinism, optimality gap, the JSON document, its schema, the markdown."""

from __future__ import annotations

import json
import math

import jsonschema
import offroad
import pytest
from offroad import paper, routes
from offroad.paper import measure

ROW_FIELDS = {
    "map_size_m",
    "planner",
    "time_ms_mean",
    "time_ms_std",
    "search_nodes",
    "path_length_m",
    "max_slope_percent",
    "max_steering_deg",
    "steering_measure",
    "terrain_cost",
    "cost_j",
    "optimality_gap",
    "min_clearance_m",
    "max_curvature",
    "feasible",
}


@pytest.fixture(scope="module")
def results():
    return paper.measure_paper(runs=2, sizes=(50,))


def test_one_row_per_planner_plus_filtered(results):
    assert [r["planner"] for r in results.rows] == [*offroad.PLANNERS, paper.FILTERED]
    for r in results.rows:
        assert ROW_FIELDS <= set(r)
        assert r["map_size_m"] == 50 and r["runs"] == 2
        assert r["time_ms_mean"] > 0 and r["time_ms_std"] >= 0


def test_rows_match_a_fresh_plan(results):
    """Nodes, length and cost in the rows are those of an independent plan + evaluate."""
    sc = offroad.scenarios.paper(50)
    for r in results.rows[: len(offroad.PLANNERS)]:
        res = offroad.plan(sc.terrain, sc.start, sc.goal, planner=r["planner"])
        m = offroad.evaluate(sc.terrain, res)
        assert r["search_nodes"] == res.search_nodes
        assert r["path_cells"] == len(res.cells)
        assert r["path_length_m"] == pytest.approx(res.length_m, rel=1e-12)
        assert r["cost_j"] == pytest.approx(m.cost_j, rel=1e-12)
        assert r["max_steering_deg"] == m.max_turn_deg
        assert r["steering_measure"] == paper.STEERING_TURN


def test_filtered_row(results):
    rows = {r["planner"]: r for r in results.rows}
    f, raw = rows[paper.FILTERED], rows["ta-bvns"]
    assert f["search_nodes"] == raw["search_nodes"]
    assert f["steering_measure"] == paper.STEERING_WHEEL
    sp = results.maps[50].smoothed
    wheelbase = results.meta["vehicle"]["wheelbase_m"]
    # The filtered row's steering is atan(L·κ_max) of the smoothed path (D13) ...
    expect = math.degrees(math.atan(wheelbase * f["max_curvature"]))
    assert f["max_steering_deg"] == pytest.approx(expect, abs=1e-9)
    assert f["max_steering_deg"] == f["front_wheel_steering_deg"]
    # ... while a raw row's is the largest turn at a grid corner.
    assert raw["max_steering_deg"] == raw["max_turn_deg"] != raw["front_wheel_steering_deg"]
    assert f["feasible"] == sp.feasible and f["violations"] == len(sp.violations)
    assert f["key_nodes"] == len(sp.key_cells) <= raw["path_cells"]
    # The filtered time includes the search, so it is not below the fastest search run.
    assert f["time_ms_mean"] >= min(results.maps[50].times_ms["ta-bvns"]) * 0.5


def test_optimality_gap(results):
    rows = {r["planner"]: r for r in results.rows}
    assert rows["optimal"]["optimality_gap"] == 0.0
    for p in offroad.PLANNERS:
        assert rows[p]["optimality_gap"] >= -1e-12, p
        assert rows[p]["optimality_gap"] == pytest.approx(
            rows[p]["cost_j"] / rows["optimal"]["cost_j"] - 1
        )


def test_runs_are_checked_identical(results):
    m = results.maps[50]
    assert all(len(ts) == 2 for ts in m.times_ms.values())
    again = paper.run_paper(runs=1, sizes=(50,))
    for a, b in zip(results.rows, again, strict=True):
        for k in (
            "search_nodes",
            "path_cells",
            "path_length_m",
            "cost_j",
            "max_slope_percent",
            "key_nodes",
        ):
            assert a[k] == b[k], (a["planner"], k)


def test_nondeterminism_is_caught(results):
    m = results.maps[50]
    other = m.plans["astar-3d"]
    with pytest.raises(offroad.InternalError):
        measure._same_plan(m.plans["ta-bvns"], other)


def test_progress_counts_every_run():
    calls = []
    paper.measure_paper(runs=1, sizes=(50,), progress=lambda d, t, lab: calls.append((d, t, lab)))
    n = len(offroad.PLANNERS) + 1
    assert [c[0] for c in calls] == list(range(1, n + 1))
    assert {c[1] for c in calls} == {n}
    assert calls[-1][2] == "50 m ta-bvns (filtered)"


def test_bad_arguments():
    with pytest.raises(offroad.InvalidParameterError):
        paper.measure_paper(runs=0, sizes=(50,))
    with pytest.raises(offroad.InvalidParameterError):
        paper.measure_paper(runs=1, sizes=())


def test_document_validates_and_is_strict_json(results):
    doc = paper.paper_document(results.rows, results.meta)
    text = json.dumps(doc, allow_nan=False)
    jsonschema.validate(json.loads(text), routes.schema("paper"))
    assert doc["schema"] == "offroad.paper" and doc["schema_version"] == routes.SCHEMA_VERSION
    for key in ("seed", "runs", "git_commit", "host", "cpu", "date_utc"):
        assert key in doc["meta"]


def test_schema_rejects_a_broken_row(results):
    doc = json.loads(json.dumps(paper.paper_document(results.rows, results.meta), allow_nan=False))
    del doc["rows"][0]["search_nodes"]
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(doc, routes.schema("paper"))


def test_infinite_curvature_becomes_null(results):
    row = {**results.rows[0], "max_curvature": math.inf}
    doc = paper.paper_document([row], results.meta)
    assert doc["rows"][0]["max_curvature"] is None
    jsonschema.validate(json.loads(json.dumps(doc, allow_nan=False)), routes.schema("paper"))


def test_markdown_has_published_and_our_numbers(results, tmp_path):
    path = paper.write_results_markdown(
        results.rows, results.meta, tmp_path / "r.md", figures_dir=tmp_path / "f"
    )
    text = path.read_text(encoding="utf-8")
    for heading in ("## Table 2", "## Table 3", "## Table 4", "## Where we agree"):
        assert heading in text
    assert "6.880 ± 0.790" in text and "1,764" in text and "33.68" in text  # published (50 m)
    rows = {r["planner"]: r for r in results.rows}
    assert f"| 739 | {rows['ta-astar']['search_nodes']:,} |" in text  # Table 3, TA-A*: paper | ours
    assert "(f/fig10_smoothing.png)" in text
    assert not list(tmp_path.glob(".*.tmp"))


def test_metadata_records_the_load_before_and_after(results):
    meta = results.meta
    for key in ("load_avg_1m_start", "load_avg_1m_end"):
        assert meta[key] is None or (isinstance(meta[key], float) and meta[key] >= 0.0)
    assert meta["cpu_count"] is None or meta["cpu_count"] >= 1


@pytest.mark.parametrize(
    ("load", "needle"),
    [
        (
            (0.2, 1.3),
            "was 0.20 before measuring and 1.30 after (this run included): the machine "
            "was otherwise idle.",
        ),
        (
            (2.5, 3.4),
            "was 2.50 before measuring and 3.40 after (this run included): other work "
            "kept about 2.5 of its 2 cores busy, which can inflate the std of the slower searches.",
        ),
        ((0.7, None), "was 0.70 before measuring: other work kept about 0.7 of its 2 cores busy"),
        (
            (None, None),
            "the run recorded no load average, so whether other work shared the "
            "machine is not known.",
        ),
    ],
)
def test_machine_remark_is_written_from_the_metadata(load, needle):
    meta = {"host": "bench-1", "cpu": "Some CPU", "cpu_count": 2}
    meta["load_avg_1m_start"], meta["load_avg_1m_end"] = load
    text = paper.machine_remark(meta)
    assert text.startswith("Measured on host `bench-1` (Some CPU, 2 cores); ")
    assert needle in text


def test_markdown_carries_the_machine_remark_of_its_run(results):
    busy = {**results.meta, "host": "busy-box", "load_avg_1m_start": 7.0}
    text = paper.results_markdown(results.rows, busy)
    assert paper.machine_remark(busy) in text
    assert "other work kept about 7.0" in text and "shared with other work" not in text
    old = {k: v for k, v in results.meta.items() if not k.startswith("load_avg")}
    assert "recorded no load average" in paper.results_markdown(results.rows, old)

"""offroad.paper: per-map rows, the ablations, determinism, optimality gap, the JSON
document and its schema, the markdown."""

from __future__ import annotations

import json
import math

import jsonschema
import numpy as np
import offroad
import pytest
from offroad import paper, routes
from offroad.paper import measure
from offroad.planning import PAPER_PLANNERS

ROW_FIELDS = {
    "map_size_m",
    "seed",
    "planner",
    "base_planner",
    "bidirectional",
    "variable_neighbourhood",
    "exponential_weighting",
    "time_ms_mean",
    "time_ms_std",
    "time_ms_median",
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
#: The fields of a 2.1 row that a 2.0 row did not have.
NEW_ROW_FIELDS = {
    "seed",
    "base_planner",
    "bidirectional",
    "variable_neighbourhood",
    "exponential_weighting",
    "time_ms_median",
}


def strict_loads(text: str):
    """json.loads that refuses NaN and Infinity (not JSON)."""

    def refuse(name: str):
        raise ValueError(f"non-standard JSON constant {name}")

    return json.loads(text, parse_constant=refuse)


@pytest.fixture(scope="module")
def results():
    return paper.measure_paper(maps=2, runs=2, map_runs=1, sizes=(50,))


@pytest.fixture(scope="module")
def doc(results):
    return paper.paper_document(results.rows, results.meta, results.map_rows)


def _rows(results, seed):
    return {r["planner"]: r for r in results.map_rows if r["seed"] == seed}


def test_every_row_on_every_map(results):
    assert [r["planner"] for r in results.rows] == list(paper.ROWS)
    assert list(paper.ROWS[: len(PAPER_PLANNERS) + 1]) == [*PAPER_PLANNERS, paper.FILTERED]
    assert [(r["seed"], r["planner"]) for r in results.map_rows] == [
        (s, p) for s in (0, 1) for p in paper.ROWS
    ]
    # The first seed's rows are its map rows, timed `runs` times; the other map `map_runs`.
    assert results.rows == [r for r in results.map_rows if r["seed"] == 0]
    for r in results.map_rows:
        assert ROW_FIELDS <= set(r)
        assert r["map_size_m"] == 50 and r["runs"] == (2 if r["seed"] == 0 else 1)
        assert r["time_ms_mean"] > 0 and r["time_ms_std"] >= 0
        assert r["time_ms_min"] <= r["time_ms_median"]


def test_rows_match_a_fresh_plan(results):
    """Nodes, length and cost in the rows are those of an independent plan + evaluate."""
    for seed in (0, 1):
        sc = offroad.scenarios.paper(50, seed=seed)
        rows = _rows(results, seed)
        for p in PAPER_PLANNERS:
            res = offroad.plan(sc.terrain, sc.start, sc.goal, planner=p)
            m = offroad.evaluate(sc.terrain, res)
            r = rows[p]
            assert r["search_nodes"] == res.search_nodes, (seed, p)
            assert r["path_cells"] == len(res.cells)
            assert r["path_length_m"] == pytest.approx(res.length_m, rel=1e-12)
            assert r["cost_j"] == pytest.approx(m.cost_j, rel=1e-12)
            assert r["max_steering_deg"] == m.max_turn_deg
            assert r["steering_measure"] == paper.STEERING_TURN
            assert r["base_planner"] == p


def test_ablation_rows_switch_each_mechanism(results):
    """Each ablation row is offroad.plan('ta-bvns') with exactly its mechanisms off."""
    differs = dict.fromkeys(paper.ABLATIONS, False)
    for seed in (0, 1):
        sc = offroad.scenarios.paper(50, seed=seed)
        rows = _rows(results, seed)
        full = rows["ta-bvns"]
        assert all(full[m] is True for m in paper.MECHANISMS)
        for name, off in paper.ABLATIONS.items():
            r = rows[name]
            assert r["base_planner"] == "ta-bvns"
            assert {m: r[m] for m in paper.MECHANISMS} == {
                m: m not in off for m in paper.MECHANISMS
            }
            direct = offroad.plan(sc.terrain, sc.start, sc.goal, planner="ta-bvns", **off)
            assert direct.options is not None
            assert all(getattr(direct.options, m) is (m not in off) for m in paper.MECHANISMS)
            assert r["search_nodes"] == direct.search_nodes, (seed, name)
            assert r["backward_nodes"] == direct.backward_nodes
            assert r["path_cells"] == len(direct.cells)
            assert r["cost_j"] == pytest.approx(
                offroad.evaluate(sc.terrain, direct).cost_j, rel=1e-12
            )
            key = ("search_nodes", "path_cells", "cost_j")
            differs[name] |= tuple(r[k] for k in key) != tuple(full[k] for k in key)
        # Without the bidirectional search there is no backward search.
        assert full["backward_nodes"] > 0
        assert rows["ta-bvns w/o bidirectional"]["backward_nodes"] == 0
        assert rows[paper.ALL_OFF]["backward_nodes"] == 0
        # All three off is TA-A*'s search.
        ta = rows["ta-astar"]
        assert all(ta[m] is False for m in paper.MECHANISMS)
        for k in ("search_nodes", "path_cells", "cost_j", "path_length_m"):
            assert rows[paper.ALL_OFF][k] == ta[k], k
    # Every switch changes the search on at least one of the two maps.
    assert all(differs.values()), differs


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
    for seed in (0, 1):
        rows = _rows(results, seed)
        assert rows["optimal"]["optimality_gap"] == 0.0
        for p in paper.ROWS:
            if p == paper.FILTERED:  # a smoothed curve is not a grid path of the 24 moves
                continue
            assert rows[p]["optimality_gap"] >= -1e-12, p
            assert rows[p]["optimality_gap"] == pytest.approx(
                rows[p]["cost_j"] / rows["optimal"]["cost_j"] - 1
            )


def test_time_median_is_the_median_of_the_runs(results):
    m = results.maps[50]
    for r in results.rows:
        assert r["time_ms_median"] == pytest.approx(float(np.median(m.times_ms[r["planner"]])))


def test_runs_are_checked_identical(results):
    m = results.maps[50]
    assert all(len(ts) == 2 for ts in m.times_ms.values())
    assert set(m.times_ms) == set(paper.ROWS)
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
    paper.measure_paper(
        maps=2,
        runs=2,
        map_runs=1,
        sizes=(50,),
        progress=lambda d, t, lab: calls.append((d, t, lab)),
    )
    n = len(paper.ROWS) * (2 + 1)
    assert [c[0] for c in calls] == list(range(1, n + 1))
    assert {c[1] for c in calls} == {n}
    assert calls[2 * len(paper.ROWS) - 1][2] == f"50 m seed 0 {paper.ALL_OFF}"
    assert calls[-1][2] == f"50 m seed 1 {paper.ALL_OFF}"


def test_map_runs_per_size():
    assert [paper.default_map_runs(s) for s in (50, 100, 200)] == [3, 3, 3]
    assert measure.map_runs_for(None, 200) == 3
    assert measure.map_runs_for(4, 200) == 4
    assert measure.map_runs_for({50: 2, 200: 5}, 200) == 5
    with pytest.raises(offroad.InvalidParameterError, match="no runs for the 100 m maps"):
        measure.map_runs_for({50: 2}, 100)
    with pytest.raises(offroad.InvalidParameterError):
        measure.map_runs_for(0, 50)


def test_bad_arguments():
    for kwargs in (
        {"runs": 0},
        {"maps": 0},
        {"sizes": ()},
        {"seed": -1},
        {"map_runs": {100: 1}},
        {"map_runs": 0},
    ):
        args = {"runs": 1, "maps": 2, "sizes": (50,), **kwargs}
        with pytest.raises(offroad.InvalidParameterError):
            paper.measure_paper(**args)


def test_metadata_names_the_maps_and_their_runs(results):
    meta = results.meta
    assert meta["maps"] == 2 and meta["seeds"] == [0, 1] and meta["seed"] == 0
    assert meta["runs"] == 2 and meta["map_runs"] == {"50": 1}
    for key in ("load_avg_1m_start", "load_avg_1m_end"):
        assert meta[key] is None or (isinstance(meta[key], float) and meta[key] >= 0.0)
    assert meta["cpu_count"] is None or meta["cpu_count"] >= 1


def test_document_validates_and_is_strict_json(doc):
    text = paper.dumps_document(doc)
    loaded = strict_loads(text)
    assert loaded == doc
    jsonschema.validate(loaded, routes.schema("paper"))
    assert doc["schema"] == "offroad.paper"
    assert doc["schema_version"] == paper.PAPER_SCHEMA_VERSION == "2.1"
    assert len(doc["map_rows"]) == 2 * len(paper.ROWS)
    assert {(a["map_size_m"], a["planner"]) for a in doc["aggregates"]} == {
        (50, p) for p in paper.ROWS
    }
    assert {c["id"] for c in doc["claims"]} == {c.id for c in paper.CLAIMS}
    for key in ("seed", "runs", "git_commit", "host", "cpu", "date_utc", "maps", "seeds"):
        assert key in doc["meta"]
    # One list entry per line: the file of 900 rows stays readable.
    assert text.count("\n") > len(doc["map_rows"]) + len(doc["claims"])


def test_strict_loads_refuses_nan():
    with pytest.raises(ValueError, match="NaN"):
        strict_loads('{"a": NaN}')


def test_schema_rejects_broken_documents(doc):
    schema = routes.schema("paper")

    def broken(edit):
        d = strict_loads(paper.dumps_document(doc))
        edit(d)
        with pytest.raises(jsonschema.ValidationError):
            jsonschema.validate(d, schema)

    broken(lambda d: d["rows"][0].pop("search_nodes"))
    broken(lambda d: d["map_rows"][3].pop("seed"))  # a 2.1 row needs the new fields
    broken(lambda d: d.pop("claims"))
    broken(lambda d: d["claims"][0].update(fraction=1.5))
    broken(lambda d: d["aggregates"][0]["metrics"].pop("optimality_gap"))
    broken(lambda d: d["aggregates"][0]["metrics"]["cost_j"].update(q1=None))
    broken(lambda d: d["map_rows"][0].update(planner="ta-bvns w/o everything"))
    broken(lambda d: d.update(schema_version="2.0"))  # 2.0 had no map_rows


def test_schema_still_accepts_a_2_0_document(doc):
    """A minor version: a document of 2.0 (meta and the table rows) validates."""
    old = {
        "schema": "offroad.paper",
        "schema_version": "2.0",
        "meta": {k: v for k, v in doc["meta"].items() if k not in ("maps", "seeds", "map_runs")},
        "rows": [
            {k: v for k, v in r.items() if k not in NEW_ROW_FIELDS}
            for r in doc["rows"]
            if r["planner"] in paper.TABLE_ROWS
        ],
    }
    jsonschema.validate(old, routes.schema("paper"))


def test_infinite_curvature_becomes_null(results):
    row = {**results.rows[0], "max_curvature": math.inf}
    d = paper.paper_document([row], results.meta)
    assert d["rows"][0]["max_curvature"] is None
    assert d["map_rows"][0]["max_curvature"] is None
    jsonschema.validate(strict_loads(paper.dumps_document(d)), routes.schema("paper"))


def test_markdown_has_published_and_our_numbers(results, doc, tmp_path):
    path = paper.write_results_markdown(doc, tmp_path / "r.md", figures_dir=tmp_path / "f")
    text = path.read_text(encoding="utf-8")
    for heading in (
        "## The paper's claims, map by map",
        "## Ablation: each mechanism of TA-BVNS-A* switched off",
        "## Tables 2-4 over the maps",
        "## What holds and what does not",
        "### Table 2",
        "### Table 3",
        "### Table 4",
        "## Full distributions over the maps",
    ):
        assert heading in text
    assert "6.880 ± 0.790" in text and "1,764" in text and "33.68" in text  # published (50 m)
    rows = {r["planner"]: r for r in results.rows}
    assert f"| 739 | {rows['ta-astar']['search_nodes']:,} |" in text  # Table 3, TA-A*: paper | ours
    assert "(f/fig10_smoothing.png)" in text
    assert "`offroad paper --maps 2 --runs 2 --map-runs 50:1`" in text
    assert not list(tmp_path.glob(".*.tmp"))


def test_markdown_states_each_claim_with_its_fraction(results, doc):
    """The claims table's cell is the count of maps on which the claim holds, computed
    here from the rows."""
    text = paper.results_markdown(doc)
    by = {s: _rows(results, s) for s in (0, 1)}
    k = sum(by[s]["ta-bvns"]["search_nodes"] < by[s]["ta-astar"]["search_nodes"] for s in (0, 1))
    line = next(
        ln for ln in text.splitlines() if "| TA-BVNS-A* expands fewer nodes than TA-A* |" in ln
    )
    assert f"| {k}/2 ({k / 2:.0%})" in line
    k = sum(by[s][paper.FILTERED]["feasible"] for s in (0, 1))
    line = next(ln for ln in text.splitlines() if "| The smoothed path is feasible |" in ln)
    assert f"| {k}/2 ({k / 2:.0%}) |" in line


def test_markdown_is_the_same_from_the_saved_json(doc):
    saved = strict_loads(paper.dumps_document(doc))
    assert paper.results_markdown(saved, "x/") == paper.results_markdown(doc, "x/")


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
    text = paper.results_markdown(paper.paper_document(results.rows, busy, results.map_rows))
    assert paper.machine_remark(busy) in text
    assert "other work kept about 7.0" in text and "shared with other work" not in text
    old = {k: v for k, v in results.meta.items() if not k.startswith("load_avg")}
    text = paper.results_markdown(paper.paper_document(results.rows, old, results.map_rows))
    assert "recorded no load average" in text


def test_markdown_states_the_spread_of_the_timed_runs(results, doc):
    """The time bullet's spread is the median std/mean of the raw rows timed more than once
    (here the first map's, timed twice; the other map once)."""
    cv = [
        r["time_ms_std"] / r["time_ms_mean"]
        for r in results.map_rows
        if r["runs"] > 1 and r["planner"] != paper.FILTERED
    ]
    assert len(cv) == len(paper.ROWS) - 1
    text = paper.results_markdown(doc)
    assert f"coefficient of variation (std / mean) of {float(np.median(cv)):.0%} at 50 m" in text

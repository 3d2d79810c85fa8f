"""offroad.paper.claims: each claim's fraction of maps, computed again here from the
rows with the paper's words read independently; the discussion follows the numbers."""

from __future__ import annotations

import copy

import numpy as np
import pytest
from offroad import InvalidInputError, paper
from offroad.paper.claims import Claim, evaluate_claims

F = paper.FILTERED
KMAX = 0.15


def _n(m, row):
    return m[row]["search_nodes"]


def _t(m, row):
    return m[row]["time_ms_median"]


#: Each claim of the paper as this test reads it, on one map's rows `m` (by row name).
INDEPENDENT = {
    "ta-astar-fewer-nodes-than-3d": lambda m: _n(m, "ta-astar") < _n(m, "astar-3d"),
    "ta-astar-lower-slope-than-3d": lambda m: (
        m["ta-astar"]["max_slope_percent"] < m["astar-3d"]["max_slope_percent"]
    ),
    "ta-astar-length-similar-to-3d": lambda m: (
        0.9 * m["astar-3d"]["path_length_m"]
        <= m["ta-astar"]["path_length_m"]
        <= 1.1 * m["astar-3d"]["path_length_m"]
    ),
    "ta-astar-cheaper-than-3d": lambda m: m["ta-astar"]["cost_j"] < m["astar-3d"]["cost_j"],
    "bvns-fewer-nodes-than-ta-astar": lambda m: _n(m, "ta-bvns") < _n(m, "ta-astar"),
    "bvns-faster-than-ta-astar": lambda m: _t(m, "ta-bvns") < _t(m, "ta-astar"),
    "bvns-fewer-nodes-than-3d": lambda m: _n(m, "ta-bvns") < _n(m, "astar-3d"),
    "bvns-faster-than-3d": lambda m: _t(m, "ta-bvns") < _t(m, "astar-3d"),
    "bvns-length-slightly-longer": lambda m: (
        m["ta-bvns"]["path_length_m"] <= 1.1 * m["ta-astar"]["path_length_m"]
    ),
    "bvns-cheaper-than-3d": lambda m: m["ta-bvns"]["cost_j"] < m["astar-3d"]["cost_j"],
    "bvns-near-optimal": lambda m: m["ta-bvns"]["optimality_gap"] <= 0.1,
    "smoothing-cuts-steering-60": lambda m: (
        m[F]["max_steering_deg"] <= 0.4 * m["ta-bvns"]["max_steering_deg"]
    ),
    "smoothed-within-curvature": lambda m: m[F]["max_curvature"] <= KMAX,
    "smoothed-feasible": lambda m: m[F]["feasible"] is True,
    "filtering-shortens": lambda m: m[F]["path_length_m"] < m["ta-bvns"]["path_length_m"],
    "bidirectional-fewer-nodes": lambda m: _n(m, "ta-bvns") < _n(m, "ta-bvns w/o bidirectional"),
    "bidirectional-faster": lambda m: _t(m, "ta-bvns") < _t(m, "ta-bvns w/o bidirectional"),
    "variable-neighbourhood-fewer-nodes": lambda m: (
        _n(m, "ta-bvns") < _n(m, "ta-bvns w/o variable neighbourhood")
    ),
    "variable-neighbourhood-faster": lambda m: (
        _t(m, "ta-bvns") < _t(m, "ta-bvns w/o variable neighbourhood")
    ),
    "exponential-weighting-fewer-nodes": lambda m: (
        _n(m, "ta-bvns") < _n(m, "ta-bvns w/o exponential weighting")
    ),
    "exponential-weighting-faster": lambda m: (
        _t(m, "ta-bvns") < _t(m, "ta-bvns w/o exponential weighting")
    ),
}


def _maps(rows):
    out = {}
    for r in rows:
        out.setdefault((r["map_size_m"], r["seed"]), {})[r["planner"]] = r
    return out


def _independent_counts(rows):
    counts = {}
    for (size, _), m in sorted(_maps(rows).items()):
        for cid, pred in INDEPENDENT.items():
            k, n = counts.get((cid, size), (0, 0))
            counts[(cid, size)] = (k + bool(pred(m)), n + 1)
    return counts


@pytest.fixture(scope="module")
def measured():
    return paper.measure_paper(maps=2, runs=1, map_runs=1, sizes=(50,))


def _random_rows(rng, seeds, sizes=(50, 100)):
    """Rows of every row name with random values of every metric the claims read."""
    rows = []
    for size in sizes:
        for seed in seeds:
            for name in paper.ROWS:
                rows.append(
                    {
                        "map_size_m": size,
                        "seed": seed,
                        "planner": name,
                        "search_nodes": int(rng.integers(10, 40)),
                        "time_ms_median": float(rng.choice([0.1, 0.2, 0.3])),
                        "max_slope_percent": float(rng.uniform(10, 40)),
                        "path_length_m": float(rng.uniform(90, 110)),
                        "cost_j": float(rng.uniform(100, 200)),
                        "optimality_gap": float(rng.uniform(0, 0.2)),
                        "max_steering_deg": float(rng.choice([20.0, 45.0, 90.0])),
                        "max_curvature": float(rng.uniform(0.1, 0.2)),
                        "feasible": bool(rng.random() < 0.5),
                    }
                )
    return rows


def test_every_claim_has_an_independent_reading():
    assert set(INDEPENDENT) == {c.id for c in paper.CLAIMS}
    assert len({c.id for c in paper.CLAIMS}) == len(paper.CLAIMS)


def test_claims_agree_with_the_independent_reading_on_random_rows():
    rng = np.random.default_rng(7)
    rows = _random_rows(rng, seeds=range(3, 15))
    got = evaluate_claims(rows, {"max_curvature_per_m": KMAX})
    expect = _independent_counts(rows)
    assert {(c["id"], c["map_size_m"]) for c in got} == set(expect)
    fractions = set()
    for c in got:
        k, n = expect[(c["id"], c["map_size_m"])]
        assert (c["holds"], c["maps"]) == (k, n) == (k, 12), c["id"]
        assert c["fraction"] == k / n
        assert len(c["failing_seeds"]) == n - k and c["first_seed"] == 3
        fractions.add(c["fraction"])
    assert len(fractions) > 5  # the random rows give mixed verdicts, not all 0 or 1


def test_claims_agree_with_the_independent_reading_on_measured_maps(measured):
    doc = paper.paper_document(measured.rows, measured.meta, measured.map_rows)
    expect = _independent_counts(measured.map_rows)
    assert len(doc["claims"]) == len(expect)
    for c in doc["claims"]:
        assert (c["holds"], c["maps"]) == expect[(c["id"], c["map_size_m"])], c["id"]
        m0 = _maps(measured.map_rows)[(50, 0)]
        assert c["first_seed"] == 0 and c["first_seed_holds"] == INDEPENDENT[c["id"]](m0)


def test_a_claim_by_hand():
    # TA-BVNS-A* against TA-A* nodes on four maps: 10/20, 30/20, 5/6, 7/14.
    rows = [
        {"map_size_m": 50, "seed": s, "planner": p, "search_nodes": n}
        for s, (a, b) in enumerate([(10, 20), (30, 20), (5, 6), (7, 14)])
        for p, n in (("ta-bvns", a), ("ta-astar", b))
    ]
    claim = next(c for c in paper.CLAIMS if c.id == "bvns-fewer-nodes-than-ta-astar")
    (c,) = evaluate_claims(rows, claims=[claim])
    assert (c["holds"], c["maps"], c["fraction"]) == (3, 4, 0.75)
    assert c["failing_seeds"] == [1] and c["first_seed_holds"] is True
    # Ratios sorted 0.5, 0.5, 5/6, 1.5: median (0.5 + 5/6)/2, q1 at h = 0.75, q3 at h = 2.25.
    r = c["ratio"]
    assert r["median"] == pytest.approx((0.5 + 5 / 6) / 2)
    assert r["q1"] == pytest.approx(0.5)
    assert r["q3"] == pytest.approx(5 / 6 + 0.25 * (1.5 - 5 / 6))
    assert c["value"] is None


def test_bounded_claims_by_hand():
    rows = [
        {"map_size_m": 50, "seed": s, "planner": F, "max_curvature": k, "feasible": ok}
        for s, (k, ok) in enumerate([(0.10, True), (0.15, True), (0.151, False)])
    ]
    ids = ("smoothed-within-curvature", "smoothed-feasible")
    claims = [c for c in paper.CLAIMS if c.id in ids]
    kappa, feasible = evaluate_claims(rows, {"max_curvature_per_m": 0.15}, claims)
    assert (kappa["holds"], kappa["failing_seeds"]) == (2, [2])  # 0.15 <= 0.15 holds
    assert kappa["value"]["median"] == 0.15 and kappa["ratio"] is None
    assert (feasible["holds"], feasible["value"], feasible["ratio"]) == (2, None, None)
    # A null curvature (non-finite in the JSON document) does not stay within any limit.
    rows[0]["max_curvature"] = None
    kappa, _ = evaluate_claims(rows, {"max_curvature_per_m": 0.15}, claims)
    assert kappa["holds"] == 1 and kappa["value"] is None


def test_ratio_within_by_hand():
    claim = Claim("x", "s", "src", "a", "v", "ratio_within", reference="b", bound=0.1)
    assert claim.holds({"v": 110.0}, {"v": 100.0}, {})
    assert claim.holds({"v": 90.0}, {"v": 100.0}, {})
    assert not claim.holds({"v": 111.0}, {"v": 100.0}, {})
    assert not claim.holds({"v": 1.0}, {"v": 0.0}, {})


def test_claim_definitions_are_checked():
    with pytest.raises(InvalidInputError):
        Claim("x", "s", "src", "a", "v", "less")  # no reference
    with pytest.raises(InvalidInputError):
        Claim("x", "s", "src", "a", "v", "at_most")  # no bound
    with pytest.raises(InvalidInputError):
        Claim("x", "s", "src", "a", "v", "true", reference="b")


def test_maps_without_both_rows_are_not_counted():
    rows = [
        {"map_size_m": 50, "seed": 0, "planner": "ta-bvns", "search_nodes": 1},
        {"map_size_m": 50, "seed": 0, "planner": "ta-astar", "search_nodes": 2},
        {"map_size_m": 50, "seed": 1, "planner": "ta-bvns", "search_nodes": 1},
    ]
    claim = next(c for c in paper.CLAIMS if c.id == "bvns-fewer-nodes-than-ta-astar")
    (c,) = evaluate_claims(rows, claims=[claim])
    assert (c["holds"], c["maps"]) == (1, 1)


def _group_of(text: str, number: str) -> str:
    """The heading of the discussion group the sentence of claim `number` is under."""
    part = text.split("## What holds and what does not", 1)[1].split("The ablation claims:")[0]
    heading = ""
    for line in part.splitlines():
        if line.startswith("- **"):
            heading = line[4:].split("**")[0]
        elif line.startswith(f"  - {number} "):
            return heading
    raise AssertionError(f"{number} is not in the discussion")


def _with_nodes(rows, by_seed):
    """`rows` with TA-BVNS-A*'s nodes set relative to TA-A*'s per seed (-1 or +1)."""
    out = copy.deepcopy(rows)
    ta = {r["seed"]: r["search_nodes"] for r in out if r["planner"] == "ta-astar"}
    for r in out:
        if r["planner"] == "ta-bvns":
            r["search_nodes"] = ta[r["seed"]] + by_seed[r["seed"]]
    return out


def test_the_discussion_follows_the_numbers(measured):
    """Flip P5 (TA-BVNS-A* expands fewer nodes than TA-A*) in the rows: its sentence
    moves between the groups, with the counts of the rows."""
    base = measured.map_rows
    three = [*copy.deepcopy(base), *({**r, "seed": 2} for r in base if r["seed"] == 1)]
    for by_seed, group, counts in (
        ({0: -1, 1: -1, 2: -1}, "Holds on every map", "3/3"),
        ({0: +1, 1: +1, 2: +1}, "Rarely or never holds", "0/3"),
        ({0: -1, 1: +1, 2: +1}, "Holds on some maps, fails on others", "1/3"),
    ):
        rows = _with_nodes(three, by_seed)
        doc = paper.paper_document([r for r in rows if r["seed"] == 0], measured.meta, rows)
        text = paper.results_markdown(doc)
        assert _group_of(text, "P5").startswith(group), (by_seed, _group_of(text, "P5"))
        assert f"  - P5 TA-BVNS-A* expands fewer nodes than TA-A*: {counts} maps at 50 m" in text
        minority = "P5 at 50 m (holds there, holds on 1/3)"
        assert (minority in text) == (by_seed[0] == -1 and counts == "1/3")

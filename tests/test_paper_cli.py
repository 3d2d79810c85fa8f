"""`offroad paper` end to end: --maps/--sizes/--runs/--map-runs, the files it writes,
the strict JSON on stdout, progress only on stderr, and the usage errors."""

from __future__ import annotations

import json
import subprocess
import sys

import jsonschema
import pytest
from offroad import paper, routes


def run(*args):
    return subprocess.run(
        [sys.executable, "-m", "offroad", "paper", *map(str, args)],
        capture_output=True,
        text=True,
        timeout=600,
    )


def strict_loads(text: str):
    def refuse(name: str):
        raise ValueError(f"non-standard JSON constant {name}")

    return json.loads(text, parse_constant=refuse)


@pytest.fixture(scope="module")
def round_trip(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper")
    p = run("--maps", 2, "--sizes", 50, "--runs", 2, "--map-runs", "50:1", "--out", out, "--json")
    assert p.returncode == 0, p.stderr
    return out, p


def test_json_on_stdout_is_the_document(round_trip):
    out, p = round_trip
    doc = strict_loads(p.stdout)  # nothing else on stdout, no NaN or Infinity
    jsonschema.validate(doc, routes.schema("paper"))
    assert doc["schema_version"] == paper.PAPER_SCHEMA_VERSION
    assert doc["meta"]["maps"] == 2 and doc["meta"]["seeds"] == [0, 1]
    assert doc["meta"]["sizes_m"] == [50] and doc["meta"]["map_runs"] == {"50": 1}
    assert {(r["seed"], r["runs"]) for r in doc["map_rows"]} == {(0, 2), (1, 1)}
    assert len(doc["map_rows"]) == 2 * len(paper.ROWS) and len(doc["rows"]) == len(paper.ROWS)
    assert {c["map_size_m"] for c in doc["claims"]} == {50}
    assert all(c["maps"] == 2 for c in doc["claims"])
    saved = strict_loads((out / "paper-results.json").read_text(encoding="utf-8"))
    assert saved == doc


def test_files_and_progress(round_trip):
    out, p = round_trip
    names = {f.name for f in out.iterdir()}
    assert {"paper-results.json", "paper-results.md"} | {n for n, _ in paper.FIGURES} <= names
    assert not [n for n in names if n.endswith(".tmp")]
    md = (out / "paper-results.md").read_text(encoding="utf-8")
    assert "`offroad paper --maps 2 --runs 2 --map-runs 50:1`" in md
    assert "50 m seed 1 ta-bvns w/o all three" in p.stderr  # the progress bar, on stderr
    assert "measured 2 maps x 1 sizes in" in p.stderr
    assert p.stdout.startswith("{") and "\r" not in p.stdout and "[#" not in p.stdout


def test_without_json_it_lists_what_it_wrote(tmp_path):
    p = run("--maps", 1, "--sizes", 50, "--runs", 1, "--out", tmp_path)
    assert p.returncode == 0, p.stderr
    lines = p.stdout.splitlines()
    assert lines[0] == f"wrote {tmp_path / 'paper-results.json'}"
    assert f"wrote {tmp_path / 'paper-results.md'}" in lines
    assert len(lines) == 2 + len(paper.FIGURES)


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["--maps", "0"], "--maps must be at least 1"),
        (["--maps", "x"], "--maps must be an integer"),
        (["--runs", "0"], "--runs must be at least 1"),
        (["--map-runs", "50:0"], "at least 1 per size"),
        (["--map-runs", "50:a"], "--map-runs must be N or SIZE:N"),
        (["--sizes", "50,50"], "names a size twice"),
        (["--sizes", "10"], "at least 20 m"),
        (["--sizes", "50", "--map-runs", "100:1"], "no runs for the 50 m maps"),
        (["--sizes", "50", "--seed", "-1"], "seed must be a non-negative integer"),
    ],
)
def test_usage_errors(args, needle, tmp_path):
    p = run(*args, "--out", tmp_path)
    assert p.returncode == 2, (p.stdout, p.stderr)
    assert needle in p.stderr and p.stdout == ""
    assert not (tmp_path / "paper-results.json").exists()

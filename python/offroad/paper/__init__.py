"""The paper's experiments (Sec. 7) on many maps: measure, then build tables, claims and figures.

One job per module: :mod:`~offroad.paper.measure` plans and times every paper
scenario of many seeds (the ablations included) and records the run's
metadata; :mod:`~offroad.paper.stats` summarises the per-map rows as
distributions; :mod:`~offroad.paper.claims` tests each claim of the paper on
every map; :mod:`~offroad.paper.published` holds the paper's own numbers;
:mod:`~offroad.paper.report` writes the JSON document and
``paper-results.md``; :mod:`~offroad.paper.figures` draws Figures 5-12 of the
first map. ``offroad paper`` (:mod:`offroad.cli.paper`) runs them in that
order. The names below are re-exported so ``offroad.paper.<name>`` reads as
before.
"""

from offroad.paper.claims import CLAIMS, Claim, evaluate_claims
from offroad.paper.figures import FIGURES, write_figures
from offroad.paper.measure import (
    ABLATIONS,
    ALL_OFF,
    MECHANISMS,
    ROWS,
    STEERING_TURN,
    STEERING_WHEEL,
    TABLE_ROWS,
    MapRun,
    PaperResults,
    default_map_runs,
    measure_paper,
    path_row,
    run_metadata,
    run_paper,
)
from offroad.paper.published import FILTERED, LABELS, PUBLISHED
from offroad.paper.report import (
    PAPER_SCHEMA_VERSION,
    dumps_document,
    machine_remark,
    paper_document,
    results_markdown,
    write_results_markdown,
)
from offroad.paper.stats import METRICS, Summary, aggregate, summarize

__all__ = [
    "ABLATIONS",
    "ALL_OFF",
    "CLAIMS",
    "FIGURES",
    "FILTERED",
    "LABELS",
    "MECHANISMS",
    "METRICS",
    "PAPER_SCHEMA_VERSION",
    "PUBLISHED",
    "ROWS",
    "STEERING_TURN",
    "STEERING_WHEEL",
    "TABLE_ROWS",
    "Claim",
    "MapRun",
    "PaperResults",
    "Summary",
    "aggregate",
    "default_map_runs",
    "dumps_document",
    "evaluate_claims",
    "machine_remark",
    "measure_paper",
    "paper_document",
    "path_row",
    "results_markdown",
    "run_metadata",
    "run_paper",
    "summarize",
    "write_figures",
    "write_results_markdown",
]

"""The paper's experiments (Sec. 7) on many maps: measure, then build tables, claims and figures.

One job per module: :mod:`~offroad.paper.rows` names the rows measured on each
map (every planner, the filtered TA-BVNS-A*, the ablations) and computes one
row's metrics; :mod:`~offroad.paper.meta` holds the timing protocol (timed runs
per map) and records the run's metadata; :mod:`~offroad.paper.measure` plans and
times every paper scenario of many seeds; :mod:`~offroad.paper.stats`
summarises the per-map rows as distributions; :mod:`~offroad.paper.claims`
tests each claim of the paper on every map; :mod:`~offroad.paper.published`
holds the paper's own numbers; :mod:`~offroad.paper.document` builds and writes
the JSON document; :mod:`~offroad.paper.tables` and
:mod:`~offroad.paper.discussion` write its Markdown tables and the sentences
from its numbers, which :mod:`~offroad.paper.report` puts together as
``paper-results.md``; :mod:`~offroad.paper.figures` draws Figures 5-12 of the
first map. ``offroad paper`` (:mod:`offroad.cli.paper`) runs them in that
order. The names below are re-exported so ``offroad.paper.<name>`` reads as
before.
"""

from offroad.paper.claims import CLAIMS, Claim, evaluate_claims
from offroad.paper.discussion import machine_remark
from offroad.paper.document import PAPER_SCHEMA_VERSION, dumps_document, paper_document
from offroad.paper.figures import FIGURES, write_figures
from offroad.paper.measure import MapRun, PaperResults, measure_paper, run_paper
from offroad.paper.meta import default_map_runs, run_metadata
from offroad.paper.published import FILTERED, LABELS, PUBLISHED
from offroad.paper.report import results_markdown, write_results_markdown
from offroad.paper.rows import (
    ABLATIONS,
    ALL_OFF,
    MECHANISMS,
    ROWS,
    STEERING_TURN,
    STEERING_WHEEL,
    TABLE_ROWS,
    path_row,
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

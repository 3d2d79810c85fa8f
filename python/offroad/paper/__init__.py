"""The paper's experiments (Sec. 7) on our maps: measure, then build tables and figures.

One job per module: :mod:`~offroad.paper.measure` plans and times every paper
scenario and records the run's metadata; :mod:`~offroad.paper.published` holds
the paper's own numbers; :mod:`~offroad.paper.report` writes the JSON document
and ``paper-results.md``; :mod:`~offroad.paper.figures` draws Figures 5-12.
``offroad paper`` (:mod:`offroad.cli.paper`) runs them in that order. The names
below are re-exported so ``offroad.paper.<name>`` reads as before.
"""

from offroad.paper.figures import FIGURES, write_figures
from offroad.paper.measure import (
    STEERING_TURN,
    STEERING_WHEEL,
    MapRun,
    PaperResults,
    measure_paper,
    path_row,
    run_metadata,
    run_paper,
)
from offroad.paper.published import FILTERED, LABELS, PUBLISHED
from offroad.paper.report import (
    machine_remark,
    paper_document,
    results_markdown,
    write_results_markdown,
)

__all__ = [
    "FIGURES",
    "FILTERED",
    "LABELS",
    "PUBLISHED",
    "STEERING_TURN",
    "STEERING_WHEEL",
    "MapRun",
    "PaperResults",
    "machine_remark",
    "measure_paper",
    "paper_document",
    "path_row",
    "results_markdown",
    "run_metadata",
    "run_paper",
    "write_figures",
    "write_results_markdown",
]

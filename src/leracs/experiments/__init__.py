"""The system-validation experiment: result rows, statistics and the report.

Importing this package is light: pandas, statsmodels and matplotlib are imported inside
the functions that need them (:mod:`leracs.experiments.stats`,
:mod:`leracs.experiments.report`, :func:`leracs.experiments.results.read_results`).
"""

from leracs.experiments.results import (
    RESULT_COLUMNS,
    ResultsError,
    TrialResult,
    append_result,
    read_results,
    read_trials,
    write_results,
)

__all__ = [
    "RESULT_COLUMNS",
    "ResultsError",
    "TrialResult",
    "append_result",
    "read_results",
    "read_trials",
    "write_results",
]

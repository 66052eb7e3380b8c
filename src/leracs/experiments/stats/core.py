"""Statistics of the validation experiment: means with 95% CI, ANOVA, Tukey HSD, t-tests.

All functions take the DataFrame of :func:`leracs.experiments.results.read_results` and
return typed results. What reproduces the thesis (App. 8.4) on its published data:

- Table 9: ``metric ~ C(setting) * C(task_type)`` fitted by OLS, ``anova_lm(typ=2)``;
  Treatment coding (the default of ``C()``); with a type II table the coding does not
  change the sums of squares, and the design is balanced, so types I and II agree.
- Table 10: ``pairwise_tukeyhsd(values, groups)`` on one factor at a time, groups in
  sorted order; ``meandiff`` is mean(group2) − mean(group1). The thesis lists the rows
  for the factors whose ANOVA main effect is significant (:func:`posthoc_pairs`).
- Table 11, simple vs complex: Welch's t-test (unequal variances); Student's t-test gives
  1.5e-6 / 2.5e-6 and would print 0.000001 / 0.000002, not the thesis's 0.000002 / 0.000003.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

from leracs.errors import LeracsError

if TYPE_CHECKING:
    import pandas as pd

#: Significance level used throughout.
ALPHA = 0.05
#: Two-sample tests for comparisons: Welch's t-test or the Mann-Whitney U test.
TwoSampleTest = Literal["welch", "student", "mannwhitney"]
TWO_SAMPLE_TESTS: tuple[str, ...] = ("welch", "student", "mannwhitney")


class StatsError(LeracsError):
    """The data cannot support the requested analysis (too few groups or values)."""


@dataclass(frozen=True)
class Metric:
    """A dependent variable: its column, a short label and the thesis's name."""

    column: str
    label: str
    title: str
    unit: str = ""
    is_rate: bool = True


METRICS: tuple[Metric, ...] = (
    Metric("tse", "TSE", "Task/Sequence Execution Success"),
    Metric("ei", "EI", "Environment Interpretation Success"),
    Metric("tsg", "TSG", "Task/Sequence Generation Success"),
    Metric("precision", "Precision", "Labeling Success (Precision)"),
    Metric("recall", "Recall", "Labeling Success (Recall/Sensitivity)"),
    Metric("f1", "F1", "Labeling Success (F1 Score)"),
    Metric("tries", "Tries", "Number of Tries", is_rate=False),
    Metric("exec_time_s", "Exec. time", "Execution Time", unit="s", is_rate=False),
)
METRIC_BY_COLUMN: dict[str, Metric] = {metric.column: metric for metric in METRICS}
#: The dependent variables of thesis Table 9, in its order.
ANOVA_METRICS: tuple[str, ...] = ("tse", "ei", "tsg", "precision", "recall", "f1")
#: The two factors of the experiment.
FACTORS: tuple[str, str] = ("setting", "task_type")
FACTOR_LABELS: dict[str, str] = {
    "setting": "Setting",
    "task_type": "Task type",
    "scenario": "Scenario",
    "specificity": "Instruction",
}


def metric(column: str) -> Metric:
    """The Metric of a column; raises StatsError naming the known ones."""
    if column not in METRIC_BY_COLUMN:
        known = ", ".join(METRIC_BY_COLUMN)
        raise StatsError(f"unknown metric {column!r}; known: {known}")
    return METRIC_BY_COLUMN[column]


def term_label(term: str) -> str:
    """'setting:task_type' -> 'Setting × Task type'."""
    return " × ".join(FACTOR_LABELS.get(part, part) for part in term.split(":"))


# --- means and confidence intervals -------------------------------------------------


@dataclass(frozen=True)
class MeanCI:
    """Mean of n values with the half width of its t-based confidence interval.

    ``half_width`` is NaN for n < 2 and 0 when all values are equal.
    """

    mean: float
    half_width: float
    n: int
    std: float
    confidence: float = 0.95

    @property
    def lower(self) -> float:
        return self.mean - self.half_width

    @property
    def upper(self) -> float:
        return self.mean + self.half_width


def mean_ci(values: Iterable[float], confidence: float = 0.95) -> MeanCI:
    """Mean and t-based CI (Student t with n − 1 degrees of freedom, sample std)."""
    from scipy import stats as sps

    data = [float(value) for value in values if not math.isnan(float(value))]
    n = len(data)
    if n == 0:
        return MeanCI(math.nan, math.nan, 0, math.nan, confidence)
    mean = math.fsum(data) / n
    if n == 1:
        return MeanCI(mean, math.nan, 1, math.nan, confidence)
    std = math.sqrt(math.fsum((value - mean) ** 2 for value in data) / (n - 1))
    t_crit = float(sps.t.ppf(0.5 + confidence / 2.0, n - 1))
    return MeanCI(mean, t_crit * std / math.sqrt(n), n, std, confidence)


@dataclass(frozen=True)
class GroupStats:
    """Mean and CI of each metric within one group (one value per grouping column)."""

    group: tuple[str, ...]
    n: int
    metrics: dict[str, MeanCI]


@dataclass(frozen=True)
class SummaryTable:
    """Metrics per group, groups in sorted order."""

    by: tuple[str, ...]
    metrics: tuple[str, ...]
    rows: tuple[GroupStats, ...]

    def row(self, *group: object) -> GroupStats:
        """The row of one group, e.g. ``table.row("simple")`` or ``table.row("simple", 4)``."""
        wanted = tuple(str(part) for part in group)
        for stats_row in self.rows:
            if stats_row.group == wanted:
                return stats_row
        raise StatsError(f"no group {wanted} in the summary by {', '.join(self.by)}")

    def to_frame(self) -> pd.DataFrame:
        """One row per group: grouping columns, n, then ``<metric>``, ``<metric>_ci``."""
        import pandas as pd

        records = []
        for stats_row in self.rows:
            record: dict[str, object] = dict(zip(self.by, stats_row.group, strict=True))
            record["n"] = stats_row.n
            for name, value in stats_row.metrics.items():
                record[name] = value.mean
                record[f"{name}_ci"] = value.half_width
            records.append(record)
        return pd.DataFrame.from_records(records)


#: Settings in the thesis's order; others follow alphabetically.
SETTING_ORDER: tuple[str, ...] = ("simple", "complex", "fuse_rack")


def _level_key(value: object) -> tuple[int, float, str]:
    text = str(value)
    try:
        return (0, float(text), "")
    except ValueError:
        if text in SETTING_ORDER:
            return (1, float(SETTING_ORDER.index(text)), "")
        return (2, 0.0, text)


def levels(frame: pd.DataFrame, column: str) -> list[str]:
    """The distinct values of a column as text, numbers in numeric order."""
    values = {str(value) for value in frame[column].dropna().unique()}
    return sorted(values, key=_level_key)


def summarize(
    frame: pd.DataFrame,
    by: Sequence[str] = ("setting",),
    metrics: Sequence[str] = tuple(METRIC_BY_COLUMN),
    confidence: float = 0.95,
) -> SummaryTable:
    """Mean and CI of each metric per group of the ``by`` columns (empty ``by``: overall)."""
    _require_columns(frame, [*by, *metrics])
    if not by:
        row = GroupStats(
            (), len(frame), {name: mean_ci(frame[name], confidence) for name in metrics}
        )
        return SummaryTable((), tuple(metrics), (row,))
    keyed = frame.assign(**{f"__{name}": frame[name].astype(str) for name in by})
    rows = []
    for key, group in keyed.groupby([f"__{name}" for name in by], sort=False):
        parts = key if isinstance(key, tuple) else (key,)
        rows.append(
            GroupStats(
                tuple(str(part) for part in parts),
                len(group),
                {name: mean_ci(group[name], confidence) for name in metrics},
            )
        )
    rows.sort(key=lambda item: tuple(_level_key(part) for part in item.group))
    return SummaryTable(tuple(by), tuple(metrics), tuple(rows))


def _require_columns(frame: pd.DataFrame, columns: Iterable[str]) -> None:
    missing = [name for name in columns if name not in frame.columns]
    if missing:
        raise StatsError(
            f"missing columns {', '.join(missing)}; have: {', '.join(map(str, frame.columns))}"
        )


# --- ANOVA ---------------------------------------------------------------------------

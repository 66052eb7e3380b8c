"""Two-group tests (thesis Table 11) and comparisons of runs; :func:`analyse` runs it all."""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from leracs.experiments.stats.anova import (
    AnovaResult,
    TukeyResult,
    anova,
    posthoc_pairs,
    tukey_hsd,
    usable_factors,
)
from leracs.experiments.stats.core import (
    ALPHA,
    ANOVA_METRICS,
    FACTOR_LABELS,
    FACTORS,
    METRIC_BY_COLUMN,
    TWO_SAMPLE_TESTS,
    MeanCI,
    StatsError,
    SummaryTable,
    TwoSampleTest,
    _require_columns,
    levels,
    mean_ci,
    metric,
    summarize,
)

if TYPE_CHECKING:
    import pandas as pd


def two_sample_test(
    a: Sequence[float], b: Sequence[float], test: TwoSampleTest = "welch"
) -> tuple[float, float]:
    """(statistic, p) of a two-sided two-sample test.

    welch: t-test with unequal variances; student: pooled variances; mannwhitney: U test.
    When both samples are constant the p-value is 1 for equal values and 0 otherwise.
    """
    import numpy as np
    from scipy import stats as sps

    if test not in TWO_SAMPLE_TESTS:
        raise StatsError(f"unknown test {test!r}; known: {', '.join(TWO_SAMPLE_TESTS)}")
    x = np.asarray(a, dtype=float)
    y = np.asarray(b, dtype=float)
    x, y = x[~np.isnan(x)], y[~np.isnan(y)]
    if len(x) < 2 or len(y) < 2:
        return math.nan, math.nan
    if np.ptp(x) == 0 and np.ptp(y) == 0:
        equal = bool(x[0] == y[0])
        return (0.0 if equal else math.inf), (1.0 if equal else 0.0)
    with warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("ignore")
        if test == "mannwhitney":
            outcome = sps.mannwhitneyu(x, y, alternative="two-sided")
        else:
            outcome = sps.ttest_ind(x, y, equal_var=(test == "student"))
    return float(outcome.statistic), float(outcome.pvalue)


@dataclass(frozen=True)
class TwoGroupTest:
    """A two-sample test of one metric between the two levels of a factor."""

    metric: str
    factor: str
    group1: str
    group2: str
    mean1: float
    mean2: float
    statistic: float
    p: float
    test: str

    def significant(self, alpha: float = ALPHA) -> bool:
        return not math.isnan(self.p) and self.p < alpha


def two_group_test(
    frame: pd.DataFrame,
    metric_column: str,
    factor: str = "setting",
    test: TwoSampleTest = "welch",
    order: Sequence[str] | None = None,
) -> TwoGroupTest:
    """Test one metric between the two levels of a factor (thesis Table 11: Welch).

    ``order`` fixes which level is group1 (default: sorted, numbers numerically).
    """
    _require_columns(frame, [metric_column, factor])
    found = list(order) if order is not None else levels(frame, factor)
    if len(found) != 2:
        raise StatsError(f"a two-group test needs exactly two levels of {factor}, got {found}")
    keys = frame[factor].astype(str)
    first = frame.loc[keys == found[0], metric_column].to_numpy(float)
    second = frame.loc[keys == found[1], metric_column].to_numpy(float)
    statistic, p = two_sample_test(first, second, test)
    return TwoGroupTest(
        metric=metric_column,
        factor=factor,
        group1=found[0],
        group2=found[1],
        mean1=mean_ci(first).mean,
        mean2=mean_ci(second).mean,
        statistic=statistic,
        p=p,
        test=test,
    )


@dataclass(frozen=True)
class Comparison:
    """One metric in one scope (a setting, or 'all') of two result sets A and B."""

    metric: str
    scope: str
    label_a: str
    label_b: str
    a: MeanCI
    b: MeanCI
    statistic: float
    p: float
    test: str

    @property
    def difference(self) -> float:
        """mean(B) − mean(A)."""
        return self.b.mean - self.a.mean

    def significant(self, alpha: float = ALPHA) -> bool:
        return not math.isnan(self.p) and self.p < alpha


def compare(
    frame_a: pd.DataFrame,
    frame_b: pd.DataFrame,
    labels: tuple[str, str] = ("A", "B"),
    metrics: Sequence[str] = tuple(METRIC_BY_COLUMN),
    test: TwoSampleTest = "welch",
    by: str = "setting",
) -> list[Comparison]:
    """Each metric of B against A per level of ``by`` found in both, then over all trials."""
    _require_columns(frame_a, [*metrics, by])
    _require_columns(frame_b, [*metrics, by])
    shared = [level for level in levels(frame_a, by) if level in set(levels(frame_b, by))]
    scopes: list[tuple[str, pd.DataFrame, pd.DataFrame]] = [
        (
            level,
            frame_a[frame_a[by].astype(str) == level],
            frame_b[frame_b[by].astype(str) == level],
        )
        for level in shared
    ]
    scopes.append(("all", frame_a, frame_b))
    comparisons = []
    for name in metrics:
        for scope, part_a, part_b in scopes:
            statistic, p = two_sample_test(part_a[name], part_b[name], test)
            comparisons.append(
                Comparison(
                    metric=name,
                    scope=scope,
                    label_a=labels[0],
                    label_b=labels[1],
                    a=mean_ci(part_a[name]),
                    b=mean_ci(part_b[name]),
                    statistic=statistic,
                    p=p,
                    test=test,
                )
            )
    return comparisons


# --- everything the report shows about one result set ---------------------------------


@dataclass(frozen=True)
class Analysis:
    """The statistics of one result set, as the report and ``leracs report`` show them."""

    n: int
    by_setting: SummaryTable
    by_task_type: SummaryTable
    by_scenario: SummaryTable
    factors: tuple[str, ...]
    anovas: tuple[AnovaResult, ...]
    tukeys: tuple[TukeyResult, ...]
    t_tests: tuple[TwoGroupTest, ...]
    notes: tuple[str, ...] = field(default=())


def analyse(
    frame: pd.DataFrame,
    anova_metrics: Sequence[str] = ANOVA_METRICS,
    alpha: float = ALPHA,
    t_test: TwoSampleTest = "welch",
) -> Analysis:
    """Summaries, ANOVA per metric, Tukey HSD for significant main effects, t-tests.

    The ANOVA uses the factors with two levels or more (two-way with interaction when
    both setting and task type vary); a metric with no variance at all is skipped.
    """
    if len(frame) == 0:
        raise StatsError("no trials to analyse")
    notes: list[str] = []
    factors = usable_factors(frame)
    for name in FACTORS:
        if name not in factors:
            notes.append(f"{FACTOR_LABELS[name]} has a single level: left out of the ANOVA.")
    anovas: list[AnovaResult] = []
    if factors:
        for name in anova_metrics:
            if frame[name].nunique(dropna=True) < 2:
                notes.append(f"{metric(name).label} is constant: no ANOVA.")
                continue
            anovas.append(anova(frame, name, factors))
    tukeys = tuple(
        tukey_hsd(frame, name, factor, alpha) for name, factor in posthoc_pairs(anovas, alpha)
    )
    t_tests: tuple[TwoGroupTest, ...] = ()
    if "setting" in factors and len(levels(frame, "setting")) == 2:
        t_tests = tuple(two_group_test(frame, name, "setting", t_test) for name in anova_metrics)
    return Analysis(
        n=len(frame),
        by_setting=summarize(frame, ("setting",)),
        by_task_type=summarize(frame, ("setting", "task_type")),
        by_scenario=summarize(frame, ("setting", "scenario")),
        factors=factors,
        anovas=tuple(anovas),
        tukeys=tukeys,
        t_tests=t_tests,
        notes=tuple(notes),
    )

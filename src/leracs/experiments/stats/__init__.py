"""Statistics of the validation experiment: means with 95% CI, ANOVA, Tukey HSD, t-tests.

:mod:`.core` (metrics, means and CIs, summaries), :mod:`.anova` (ANOVA, Tukey HSD),
:mod:`.compare` (two-group tests, comparisons of runs, :func:`analyse`). See
:mod:`.core` for what reproduces the thesis.
"""

from __future__ import annotations

from leracs.experiments.stats.anova import (
    AnovaResult,
    AnovaTerm,
    TukeyResult,
    TukeyRow,
    anova,
    posthoc_pairs,
    tukey_hsd,
    usable_factors,
)
from leracs.experiments.stats.compare import (
    Analysis,
    Comparison,
    TwoGroupTest,
    analyse,
    compare,
    two_group_test,
    two_sample_test,
)
from leracs.experiments.stats.core import (
    ALPHA,
    ANOVA_METRICS,
    FACTOR_LABELS,
    FACTORS,
    METRIC_BY_COLUMN,
    METRICS,
    SETTING_ORDER,
    TWO_SAMPLE_TESTS,
    GroupStats,
    MeanCI,
    Metric,
    StatsError,
    SummaryTable,
    TwoSampleTest,
    levels,
    mean_ci,
    metric,
    summarize,
    term_label,
)

__all__ = [
    "ALPHA",
    "ANOVA_METRICS",
    "FACTORS",
    "FACTOR_LABELS",
    "METRICS",
    "METRIC_BY_COLUMN",
    "SETTING_ORDER",
    "TWO_SAMPLE_TESTS",
    "Analysis",
    "AnovaResult",
    "AnovaTerm",
    "Comparison",
    "GroupStats",
    "MeanCI",
    "Metric",
    "StatsError",
    "SummaryTable",
    "TukeyResult",
    "TukeyRow",
    "TwoGroupTest",
    "TwoSampleTest",
    "analyse",
    "anova",
    "compare",
    "levels",
    "mean_ci",
    "metric",
    "posthoc_pairs",
    "summarize",
    "term_label",
    "tukey_hsd",
    "two_group_test",
    "two_sample_test",
    "usable_factors",
]

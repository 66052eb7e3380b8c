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
import warnings
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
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


@dataclass(frozen=True)
class AnovaTerm:
    """One row of an ANOVA table: a main effect or an interaction."""

    term: str
    df: float
    sum_sq: float
    f: float
    p: float

    @property
    def label(self) -> str:
        return term_label(self.term)

    def significant(self, alpha: float = ALPHA) -> bool:
        return not math.isnan(self.p) and self.p < alpha


@dataclass(frozen=True)
class AnovaResult:
    """ANOVA of one metric: factor terms (mains, then interaction) and the residual."""

    metric: str
    factors: tuple[str, ...]
    terms: tuple[AnovaTerm, ...]
    residual_df: float
    residual_sum_sq: float
    n: int
    typ: int
    formula: str

    def term(self, name: str) -> AnovaTerm:
        """The row of a term: 'setting', 'task_type' or 'setting:task_type'."""
        for row in self.terms:
            if row.term == name:
                return row
        known = ", ".join(row.term for row in self.terms)
        raise StatsError(f"no term {name!r} in the ANOVA of {self.metric}; terms: {known}")


def usable_factors(frame: pd.DataFrame, factors: Sequence[str] = FACTORS) -> tuple[str, ...]:
    """The factors with at least two levels in the data."""
    return tuple(name for name in factors if name in frame and len(levels(frame, name)) >= 2)


def anova(
    frame: pd.DataFrame,
    metric_column: str,
    factors: Sequence[str] = FACTORS,
    typ: int = 2,
) -> AnovaResult:
    """ANOVA with interaction of one metric over one or two factors (OLS, statsmodels).

    Two factors give ``metric ~ C(a) * C(b)`` (thesis Table 9 with the defaults); one
    gives a one-way ANOVA. A term whose F cannot be computed (no residual variance) has
    F and p NaN. Raises StatsError when a factor has fewer than two levels.
    """
    import numpy as np
    import statsmodels.formula.api as smf
    from statsmodels.stats.anova import anova_lm

    if not 1 <= len(factors) <= 2:
        raise StatsError(f"ANOVA takes one or two factors, got {len(factors)}")
    _require_columns(frame, [metric_column, *factors])
    for name in factors:
        if len(levels(frame, name)) < 2:
            raise StatsError(
                f"factor {name} has fewer than two levels ({', '.join(levels(frame, name))}); "
                "ANOVA needs at least two"
            )
    data = frame[[metric_column, *factors]].dropna().copy()
    for name in factors:
        data[name] = data[name].astype(str)
    rhs = " * ".join(f"C({name})" for name in factors)
    formula = f"{metric_column} ~ {rhs}"
    with warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("ignore")
        fitted = smf.ols(formula, data=data).fit()
        table = anova_lm(fitted, typ=typ)
    terms = []
    for index, row in table.iterrows():
        name = str(index)
        if name in ("Residual", "Intercept"):
            continue
        plain = ":".join(part.removeprefix("C(").removesuffix(")") for part in name.split(":"))
        terms.append(
            AnovaTerm(
                plain,
                float(row["df"]),
                float(row["sum_sq"]),
                _finite_or_nan(row["F"]),
                _finite_or_nan(row["PR(>F)"]),
            )
        )
    return AnovaResult(
        metric=metric_column,
        factors=tuple(factors),
        terms=tuple(terms),
        residual_df=float(table.loc["Residual", "df"]),
        residual_sum_sq=float(table.loc["Residual", "sum_sq"]),
        n=len(data),
        typ=typ,
        formula=formula,
    )


def _finite_or_nan(value: object) -> float:
    number = float(value)  # type: ignore[arg-type]
    return number if math.isfinite(number) else math.nan


# --- post-hoc tests ------------------------------------------------------------------


@dataclass(frozen=True)
class TukeyRow:
    """One pair of a Tukey HSD test; ``meandiff`` = mean(group2) − mean(group1)."""

    group1: str
    group2: str
    meandiff: float
    p_adj: float
    lower: float
    upper: float
    reject: bool


@dataclass(frozen=True)
class TukeyResult:
    """Tukey HSD of one metric over the levels of one factor."""

    metric: str
    factor: str
    alpha: float
    rows: tuple[TukeyRow, ...]

    def pair(self, group1: object, group2: object) -> TukeyRow:
        for row in self.rows:
            if (row.group1, row.group2) == (str(group1), str(group2)):
                return row
        raise StatsError(f"no pair {group1} / {group2} in the Tukey test over {self.factor}")


def tukey_hsd(
    frame: pd.DataFrame, metric_column: str, factor: str, alpha: float = ALPHA
) -> TukeyResult:
    """Tukey HSD (statsmodels ``pairwise_tukeyhsd``) over the levels of one factor.

    Pairs with zero pooled variance have p NaN and are not rejected.
    """
    import numpy as np
    from statsmodels.stats.multicomp import pairwise_tukeyhsd

    _require_columns(frame, [metric_column, factor])
    data = frame[[metric_column, factor]].dropna()
    found = levels(data, factor)
    if len(found) < 2:
        raise StatsError(f"Tukey HSD over {factor} needs two levels or more, found {found}")
    numeric = all(_level_key(level)[0] == 0 for level in found)
    column = data[factor]
    groups = column.astype(float).to_numpy() if numeric else column.astype(str).to_numpy()
    with warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("ignore")
        result = pairwise_tukeyhsd(data[metric_column].to_numpy(float), groups, alpha=alpha)
    names = [str(name) for name in result.groupsunique]
    rows = []
    pair_index = 0
    for first in range(len(names)):
        for second in range(first + 1, len(names)):
            p_adj = _finite_or_nan(result.pvalues[pair_index])
            low, high = result.confint[pair_index]
            rows.append(
                TukeyRow(
                    group1=_level_text(names[first]),
                    group2=_level_text(names[second]),
                    meandiff=float(result.meandiffs[pair_index]),
                    p_adj=p_adj,
                    lower=float(low),
                    upper=float(high),
                    reject=bool(result.reject[pair_index]) and not math.isnan(p_adj),
                )
            )
            pair_index += 1
    return TukeyResult(metric_column, factor, alpha, tuple(rows))


def _level_text(name: str) -> str:
    """'4.0' -> '4' so numeric levels read as the thesis prints them."""
    try:
        number = float(name)
    except ValueError:
        return name
    return str(int(number)) if number.is_integer() else name


def posthoc_pairs(anovas: Iterable[AnovaResult], alpha: float = ALPHA) -> list[tuple[str, str]]:
    """(metric, factor) pairs whose ANOVA main effect is significant, as thesis Table 10."""
    pairs = []
    for result in anovas:
        for name in result.factors:
            if result.term(name).significant(alpha):
                pairs.append((result.metric, name))
    return pairs


# --- two-group tests and comparisons -------------------------------------------------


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

"""Two-way ANOVA (thesis Table 9), Tukey HSD (Table 10) and the pairs the thesis lists."""

from __future__ import annotations

import math
import warnings
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

from leracs.experiments.stats.core import (
    ALPHA,
    FACTORS,
    StatsError,
    _level_key,
    _require_columns,
    levels,
    term_label,
)

if TYPE_CHECKING:
    import pandas as pd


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

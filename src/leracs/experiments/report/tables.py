"""The tables of the validation report: metrics with CIs, ANOVA, Tukey HSD, t-tests,
comparisons, and the figures per condition with the stage where failed trials failed."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

from leracs.experiments.report.document import (
    Table,
    _metric_heading,
    fmt,
    fmt_ci,
    fmt_p,
    task_letter,
)
from leracs.experiments.stats import (
    ALPHA,
    FACTOR_LABELS,
    Analysis,
    AnovaResult,
    Comparison,
    SummaryTable,
    metric,
)

if TYPE_CHECKING:
    pass


CONTROL_METRICS: tuple[str, ...] = ("tse", "ei", "tsg")
VISION_METRICS: tuple[str, ...] = ("precision", "recall", "f1")
TEST_NAMES: dict[str, str] = {
    "welch": "Welch's t-test (two-sided, unequal variances)",
    "student": "Student's t-test (two-sided, pooled variance)",
    "mannwhitney": "Mann-Whitney U test (two-sided)",
}



# --- tables --------------------------------------------------------------------------


def _digits(column: str) -> int:
    return 1 if column == "exec_time_s" else 2 if column == "tries" else 3


def _summary_table(
    summary: SummaryTable, caption: str, task_types: Sequence[str] | None = None
) -> Table:
    """One row per group; ``task_types`` adds a task-type column after the groups."""
    header = [FACTOR_LABELS.get(name, name) for name in summary.by]
    if task_types is not None:
        header.append("Task type")
    text_columns = len(header)
    header += ["n", *(_metric_heading(name) for name in summary.metrics)]
    rows = []
    for index, stats_row in enumerate(summary.rows):
        cells = [
            task_letter(part) if name == "task_type" else part
            for name, part in zip(summary.by, stats_row.group, strict=True)
        ]
        if task_types is not None:
            cells.append(task_types[index])
        cells.append(str(stats_row.n))
        cells += [
            fmt_ci(value.mean, value.half_width, _digits(name))
            for name, value in stats_row.metrics.items()
        ]
        rows.append(cells)
    return Table(header, rows, caption, numeric_from=text_columns)


def _anova_table(anovas: Sequence[AnovaResult], alpha: float) -> Table:
    header = ["Metric", "Term", "df", "Sum of squares", "F", "p", "Significant"]
    rows = []
    for result in anovas:
        for term in result.terms:
            rows.append(
                [
                    metric(result.metric).title,
                    f"C({term.label})",
                    fmt(term.df, 0),
                    fmt(term.sum_sq, 2),
                    fmt(term.f, 3),
                    fmt_p(term.p, 3),
                    "yes" if term.significant(alpha) else "no",
                ]
            )
    if anovas:
        first = anovas[0]
        caption = (
            f"ANOVA (type {'I' * first.typ if first.typ < 4 else first.typ}), "
            f"residual df {fmt(first.residual_df, 0)}, n = {first.n}"
        )
    else:
        caption = "ANOVA"
    return Table(header, rows, caption, numeric_from=2)


def anova_text(anovas: Sequence[AnovaResult], alpha: float = ALPHA) -> str:
    """The ANOVA tables as fixed-width text (F and p to 3 decimals), for a terminal."""
    if not anovas:
        return "no ANOVA (no factor with two levels, or constant metrics)"
    table = _anova_table(anovas, alpha)
    rows = [list(table.header), *[list(row) for row in table.rows]]
    widths = [max(len(row[index]) for row in rows) for index in range(len(table.header))]
    lines = [table.caption]
    for number, row in enumerate(rows):
        lines.append(
            "  ".join(
                cell.ljust(width) if index < 2 else cell.rjust(width)
                for index, (cell, width) in enumerate(zip(row, widths, strict=True))
            ).rstrip()
        )
        if number == 0:
            lines.append("  ".join("-" * width for width in widths))
    return "\n".join(lines)


def _tukey_tables(analysis: Analysis) -> list[Table]:
    tables = []
    for result in analysis.tukeys:
        header = ["Group1", "Group2", "Mean difference", "p", "Lower", "Upper", "Reject"]
        rows = [
            [
                row.group1,
                row.group2,
                fmt(row.meandiff, 4),
                fmt(row.p_adj, 4),
                fmt(row.lower, 4),
                fmt(row.upper, 4),
                "yes" if row.reject else "no",
            ]
            for row in result.rows
        ]
        caption = f"{metric(result.metric).title}: {FACTOR_LABELS.get(result.factor)}"
        tables.append(Table(header, rows, caption, numeric_from=2))
    return tables


def _t_test_table(analysis: Analysis, alpha: float) -> Table | None:
    if not analysis.t_tests:
        return None
    first = analysis.t_tests[0]
    header = [
        "Metric",
        f"Mean {first.group1}",
        f"Mean {first.group2}",
        "t",
        "p",
        "Significant",
    ]
    rows = [
        [
            metric(test.metric).title,
            fmt(test.mean1, 4),
            fmt(test.mean2, 4),
            fmt(test.statistic, 3),
            fmt_p(test.p, 6),
            "yes" if test.significant(alpha) else "no",
        ]
        for test in analysis.t_tests
    ]
    caption = f"{TEST_NAMES[first.test]}: {first.group1} vs {first.group2}"
    return Table(header, rows, caption)


def _comparison_table(comparisons: Sequence[Comparison], alpha: float) -> Table:
    first = comparisons[0]
    header = [
        "Metric",
        "Setting",
        f"{first.label_a} (A)",
        f"{first.label_b} (B)",
        "B − A",
        "p",
        "Significant",
    ]
    rows = []
    for item in comparisons:
        digits = _digits(item.metric)
        rows.append(
            [
                _metric_heading(item.metric),
                item.scope,
                fmt_ci(item.a.mean, item.a.half_width, digits),
                fmt_ci(item.b.mean, item.b.half_width, digits),
                f"{item.difference:+.{digits}f}" if not math.isnan(item.difference) else "n/a",
                fmt_p(item.p, 3),
                "yes" if item.significant(alpha) else "no",
            ]
        )
    return Table(header, rows, f"{first.label_b} against {first.label_a}", numeric_from=2)

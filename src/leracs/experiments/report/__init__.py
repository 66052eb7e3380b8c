"""The report of the validation experiment: Markdown and self-contained HTML with figures.

:func:`write_report` takes one or more labelled result sets (DataFrames of
:func:`leracs.experiments.results.read_results`) and writes ``report.md`` (figures
linked from ``figures/``) and ``report.html`` (figures embedded), containing per result
set: metrics with 95% CI by setting, by setting and task type and by scenario; the
ANOVA table; Tukey HSD rows for significant main effects; Welch t-tests between two
settings; bar charts with 95% CI and heatmaps per scenario in the manner of thesis
Figs. 12-15; with a ``condition`` column, a table per condition with the stages where
trials failed, and figures by task type per condition. With several result sets a
comparison section puts each set beside the first, metric by metric, with the
difference and the p-value of a two-sample test.

The parts: :mod:`.document` (the document model and number formats, shared with the
persona report), :mod:`.tables`, :mod:`.figures`, :mod:`.assembly`.
"""

from __future__ import annotations

from leracs.experiments.report.assembly import write_report
from leracs.experiments.report.document import (
    Document,
    FigureBlock,
    Heading,
    Paragraph,
    Table,
    fmt,
    fmt_ci,
    fmt_p,
    html_table,
    markdown_table,
    task_letter,
)
from leracs.experiments.report.figures import grouped_bars, new_figure, save_figure
from leracs.experiments.report.tables import anova_text

__all__ = [
    "Document",
    "FigureBlock",
    "Heading",
    "Paragraph",
    "Table",
    "anova_text",
    "fmt",
    "fmt_ci",
    "fmt_p",
    "grouped_bars",
    "html_table",
    "markdown_table",
    "new_figure",
    "save_figure",
    "task_letter",
    "write_report",
]

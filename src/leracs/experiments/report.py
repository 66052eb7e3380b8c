"""The report of the validation experiment: Markdown and self-contained HTML with figures.

:func:`write_report` takes one or more labelled result sets (DataFrames of
:func:`leracs.experiments.results.read_results`) and writes ``report.md`` (figures
linked from ``figures/``) and ``report.html`` (figures embedded), containing per result
set: metrics with 95% CI by setting, by setting and task type and by scenario; the
ANOVA table; Tukey HSD rows for significant main effects; Welch t-tests between two
settings; bar charts with 95% CI and heatmaps per scenario in the manner of thesis
Figs. 12-15. With several result sets a comparison section puts each set beside the
first, metric by metric, with the difference and the p-value of a two-sample test.
"""

from __future__ import annotations

import base64
import html
import math
import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from leracs.experiments.stats import (
    ALPHA,
    ANOVA_METRICS,
    FACTOR_LABELS,
    METRIC_BY_COLUMN,
    Analysis,
    AnovaResult,
    Comparison,
    StatsError,
    SummaryTable,
    TwoSampleTest,
    analyse,
    compare,
    levels,
    mean_ci,
    metric,
)

if TYPE_CHECKING:
    import pandas as pd
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

CONTROL_METRICS: tuple[str, ...] = ("tse", "ei", "tsg")
VISION_METRICS: tuple[str, ...] = ("precision", "recall", "f1")
TEST_NAMES: dict[str, str] = {
    "welch": "Welch's t-test (two-sided, unequal variances)",
    "student": "Student's t-test (two-sided, pooled variance)",
    "mannwhitney": "Mann-Whitney U test (two-sided)",
}
_SETTING_COLOURS: dict[str, str] = {"simple": "#4c72b0", "complex": "#dd8452"}
_OTHER_COLOURS: tuple[str, ...] = ("#55a868", "#c44e52", "#8172b3", "#937860", "#da8bc3")
_CI_COLOUR = "#555555"


# --- formatting ----------------------------------------------------------------------


def fmt(value: float, digits: int = 3) -> str:
    """A number with fixed decimals; NaN as 'n/a'."""
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "n/a"
    if math.isinf(value):
        return "inf" if value > 0 else "-inf"
    return f"{value:.{digits}f}"


def fmt_p(p: float, digits: int = 3) -> str:
    """A p-value with fixed decimals, '< 0.001' below the last decimal."""
    if p is None or math.isnan(p):
        return "n/a"
    floor = 10.0**-digits
    return f"< {floor:.{digits}f}" if p < floor else f"{p:.{digits}f}"


def fmt_ci(mean: float, half_width: float, digits: int = 3) -> str:
    """'0.940 ± 0.068' (the half width of the CI)."""
    if math.isnan(half_width):
        return fmt(mean, digits)
    return f"{fmt(mean, digits)} ± {fmt(half_width, digits)}"


def task_letter(level: str) -> str:
    """'1' -> '(a.)' as the thesis names task types; other text unchanged."""
    letters = "abcde"
    if level.isdigit() and 1 <= int(level) <= len(letters):
        return f"({letters[int(level) - 1]}.)"
    return level


def _metric_heading(column: str) -> str:
    info = metric(column)
    return f"{info.label} ({info.unit})" if info.unit else info.label


def _slug(text: str) -> str:
    return re.sub(r"[^a-z0-9]+", "-", text.lower()).strip("-") or "results"


# --- a tiny document model rendered to Markdown and HTML ------------------------------


@dataclass(frozen=True)
class _Heading:
    level: int
    text: str


@dataclass(frozen=True)
class _Paragraph:
    text: str


@dataclass(frozen=True)
class _Table:
    header: Sequence[str]
    rows: Sequence[Sequence[str]]
    caption: str = ""
    numeric_from: int = 1  # columns from this index on are right-aligned


@dataclass(frozen=True)
class _Figure:
    path: Path
    caption: str


@dataclass
class _Document:
    blocks: list[_Heading | _Paragraph | _Table | _Figure] = field(default_factory=list)

    def heading(self, level: int, text: str) -> None:
        self.blocks.append(_Heading(level, text))

    def paragraph(self, text: str) -> None:
        self.blocks.append(_Paragraph(text))

    def table(self, table: _Table) -> None:
        self.blocks.append(table)

    def figure(self, path: Path | None, caption: str) -> None:
        if path is not None:
            self.blocks.append(_Figure(path, caption))

    def markdown(self, base: Path) -> str:
        parts: list[str] = []
        for block in self.blocks:
            if isinstance(block, _Heading):
                parts.append(f"{'#' * block.level} {block.text}")
            elif isinstance(block, _Paragraph):
                parts.append(block.text)
            elif isinstance(block, _Table):
                parts.append(_markdown_table(block))
            else:
                link = block.path.relative_to(base).as_posix()
                parts.append(f"![{block.caption}]({link})\n\n*{block.caption}*")
        return "\n\n".join(parts) + "\n"

    def html(self, title: str) -> str:
        body: list[str] = []
        for block in self.blocks:
            if isinstance(block, _Heading):
                body.append(f"<h{block.level}>{html.escape(block.text)}</h{block.level}>")
            elif isinstance(block, _Paragraph):
                body.append(f"<p>{html.escape(block.text)}</p>")
            elif isinstance(block, _Table):
                body.append(_html_table(block))
            else:
                data = base64.b64encode(block.path.read_bytes()).decode("ascii")
                caption = html.escape(block.caption)
                body.append(
                    f'<figure><img src="data:image/png;base64,{data}" alt="{caption}">'
                    f"<figcaption>{caption}</figcaption></figure>"
                )
        return _HTML_PAGE.format(title=html.escape(title), body="\n".join(body))


def _md_cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def _markdown_table(table: _Table) -> str:
    lines = []
    if table.caption:
        lines.append(f"**{table.caption}**\n")
    lines.append("| " + " | ".join(_md_cell(cell) for cell in table.header) + " |")
    lines.append(
        "|"
        + "|".join(
            "---:" if index >= table.numeric_from else ":---" for index in range(len(table.header))
        )
        + "|"
    )
    for row in table.rows:
        lines.append("| " + " | ".join(_md_cell(cell) for cell in row) + " |")
    return "\n".join(lines)


def _html_table(table: _Table) -> str:
    def cells(row: Sequence[str], tag: str) -> str:
        return "".join(
            f'<{tag} class="{"num" if index >= table.numeric_from else "txt"}">'
            f"{html.escape(cell)}</{tag}>"
            for index, cell in enumerate(row)
        )

    caption = f"<caption>{html.escape(table.caption)}</caption>" if table.caption else ""
    rows = "\n".join(f"<tr>{cells(row, 'td')}</tr>" for row in table.rows)
    return (
        f"<table>{caption}<thead><tr>{cells(table.header, 'th')}</tr></thead>"
        f"<tbody>\n{rows}\n</tbody></table>"
    )


_HTML_PAGE = """<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>{title}</title>
<style>
body {{ font-family: system-ui, sans-serif; max-width: 72rem; margin: 2rem auto;
       padding: 0 1rem; color: #222; }}
table {{ border-collapse: collapse; margin: 1rem 0; font-size: 0.9rem; }}
caption {{ text-align: left; font-weight: bold; padding-bottom: 0.3rem; }}
th, td {{ border: 1px solid #ccc; padding: 0.25rem 0.5rem; }}
th {{ background: #f0f0f0; }}
td.num, th.num {{ text-align: right; font-variant-numeric: tabular-nums; }}
figure {{ margin: 1rem 0; }}
figure img {{ max-width: 100%; }}
figcaption {{ font-style: italic; color: #555; }}
</style>
</head>
<body>
{body}
</body>
</html>
"""


# --- tables --------------------------------------------------------------------------


def _digits(column: str) -> int:
    return 1 if column == "exec_time_s" else 2 if column == "tries" else 3


def _summary_table(
    summary: SummaryTable, caption: str, task_types: Sequence[str] | None = None
) -> _Table:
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
    return _Table(header, rows, caption, numeric_from=text_columns)


def _anova_table(anovas: Sequence[AnovaResult], alpha: float) -> _Table:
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
    return _Table(header, rows, caption, numeric_from=2)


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


def _tukey_tables(analysis: Analysis) -> list[_Table]:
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
        tables.append(_Table(header, rows, caption, numeric_from=2))
    return tables


def _t_test_table(analysis: Analysis, alpha: float) -> _Table | None:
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
    return _Table(header, rows, caption)


def _comparison_table(comparisons: Sequence[Comparison], alpha: float) -> _Table:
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
    return _Table(header, rows, f"{first.label_b} against {first.label_a}", numeric_from=2)


# --- figures -------------------------------------------------------------------------


def _new_figure(width_in: float, height_in: float) -> Figure:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    figure = Figure(figsize=(width_in, height_in), layout="constrained")
    FigureCanvasAgg(figure)
    return figure


def _save(figure: Figure, path: Path, dpi: int) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, dpi=dpi, format="png")
    return path


def _outside_legend(figure: Figure, axes: Axes) -> None:
    handles, labels = axes.get_legend_handles_labels()
    if handles:
        figure.legend(handles, labels, loc="outside right upper", fontsize=8, frameon=False)


def _colours(names: Sequence[str]) -> dict[str, str]:
    colours = {}
    spare = iter(_OTHER_COLOURS * (1 + len(names) // len(_OTHER_COLOURS)))
    for name in names:
        colours[name] = _SETTING_COLOURS.get(name) or next(spare)
    return colours


def _grouped_bars(
    axes: Axes,
    frame: pd.DataFrame,
    column: str,
    x_column: str,
    hue_column: str,
    x_levels: Sequence[str],
    hue_levels: Sequence[str],
    colours: dict[str, str],
    dots: bool = False,
    mean_lines: bool = False,
    annotate: bool = False,
    x_colours: dict[str, str] | None = None,
) -> None:
    """Bars of the mean with 95% CI error bars, x groups by hue; optional trial dots.

    ``x_colours`` colours bars by their x level instead of their hue.
    """
    import numpy as np

    width = 0.8 / max(1, len(hue_levels))
    x_keys = frame[x_column].astype(str)
    hue_keys = frame[hue_column].astype(str)
    rng = np.random.default_rng(0)
    for hue_index, hue in enumerate(hue_levels):
        offsets = np.arange(len(x_levels)) + (hue_index - (len(hue_levels) - 1) / 2) * width
        means, errors = [], []
        for x_level in x_levels:
            values = frame.loc[(x_keys == x_level) & (hue_keys == hue), column]
            summary = mean_ci(values)
            means.append(summary.mean)
            errors.append(0.0 if math.isnan(summary.half_width) else summary.half_width)
            if dots and len(values):
                position = offsets[len(means) - 1]
                jitter = rng.uniform(-width / 4, width / 4, len(values))
                axes.scatter(position + jitter, values, s=8, color="black", alpha=0.5, zorder=3)
        bars = axes.bar(
            offsets,
            np.nan_to_num(means),
            width=width * 0.95,
            yerr=errors,
            color=[x_colours[level] for level in x_levels] if x_colours else colours[hue],
            ecolor=_CI_COLOUR,
            capsize=3,
            label=hue,
            zorder=2,
        )
        if annotate:
            for bar, value, error in zip(bars, means, errors, strict=True):
                if math.isnan(value):
                    continue
                axes.annotate(
                    f"{value:.2f}",
                    (bar.get_x() + bar.get_width() / 2, value / 2),
                    ha="center",
                    va="center",
                    color="white",
                    fontsize=8,
                    fontweight="bold",
                )
                if error > 0:
                    axes.annotate(
                        f"±{error:.2f}",
                        (bar.get_x() + bar.get_width() / 2, value + error),
                        xytext=(0, 2),
                        textcoords="offset points",
                        ha="center",
                        va="bottom",
                        color=_CI_COLOUR,
                        fontsize=7,
                    )
        if mean_lines:
            overall = frame.loc[hue_keys == hue, column].mean()
            axes.axhline(overall, color=colours[hue], linestyle=":", linewidth=1.2, zorder=1)
    axes.set_xticks(range(len(x_levels)))
    axes.set_xticklabels(
        [task_letter(level) if x_column == "task_type" else level for level in x_levels]
    )
    axes.grid(axis="y", alpha=0.3, zorder=0)
    if column in METRIC_BY_COLUMN and metric(column).is_rate:
        axes.set_ylim(0, 1.12)


def _figure_by_setting(frame: pd.DataFrame, path: Path, dpi: int) -> Path:
    """Thesis Fig. 12: mean of each metric per setting with 95% CI."""
    settings = levels(frame, "setting")
    colours = _colours(settings)
    figure = _new_figure(9, 5.2)
    grid = figure.subplots(2, 3, squeeze=False)
    frame = frame.assign(_all="all")
    for row, columns in enumerate((CONTROL_METRICS, VISION_METRICS)):
        for col, column in enumerate(columns):
            axes = grid[row][col]
            _grouped_bars(
                axes,
                frame,
                column,
                "setting",
                "_all",
                settings,
                ["all"],
                {"all": "grey"},
                annotate=True,
                x_colours=colours,
            )
            axes.set_title(metric(column).label)
    figure.suptitle("Metrics by setting (mean, 95% CI)")
    return _save(figure, path, dpi)


def _figure_by_task_type(frame: pd.DataFrame, path: Path, dpi: int) -> Path:
    """Each metric per task type, bars per setting, 95% CI error bars."""
    settings = levels(frame, "setting")
    task_types = levels(frame, "task_type")
    colours = _colours(settings)
    columns = [*CONTROL_METRICS, *VISION_METRICS, "tries", "exec_time_s"]
    figure = _new_figure(12, 5.6)
    grid = figure.subplots(2, 4, squeeze=False)
    for index, column in enumerate(columns):
        axes = grid[index // 4][index % 4]
        _grouped_bars(axes, frame, column, "task_type", "setting", task_types, settings, colours)
        axes.set_title(_metric_heading(column))
        axes.set_xlabel("task type")
    _outside_legend(figure, grid[0][0])
    figure.suptitle("Metrics by task type and setting (mean, 95% CI)")
    return _save(figure, path, dpi)


def _figure_by_specificity(frame: pd.DataFrame, path: Path, dpi: int) -> Path | None:
    """Thesis Fig. 15: tries, TSG and TSE by task type, general vs scene-specific."""
    if "specificity" not in frame or frame["specificity"].isna().all():
        return None
    kinds = levels(frame, "specificity")
    settings = levels(frame, "setting")
    task_types = levels(frame, "task_type")
    colours = dict(zip(kinds, ("#8da0cb", "#fc8d62", *_OTHER_COLOURS), strict=False))
    figure = _new_figure(10, 2.9 * len(settings) + 0.4)
    grid = figure.subplots(len(settings), 3, squeeze=False)
    for row, setting in enumerate(settings):
        part = frame[frame["setting"].astype(str) == setting]
        for col, column in enumerate(("tries", "tsg", "tse")):
            axes = grid[row][col]
            _grouped_bars(
                axes,
                part,
                column,
                "task_type",
                "specificity",
                task_types,
                kinds,
                colours,
                dots=True,
                mean_lines=True,
            )
            axes.set_title(f"{metric(column).label} — {setting}")
            axes.set_xlabel("task type")
    _outside_legend(figure, grid[0][0])
    figure.suptitle("Tries, TSG and TSE by task type: general vs scene-specific instructions")
    return _save(figure, path, dpi)


def _figure_by_scenario(
    frame: pd.DataFrame, columns: Sequence[str], title: str, path: Path, dpi: int
) -> Path:
    """Thesis Figs. 13a/14a: per-scenario means with trial dots, 95% CI, overall means."""
    settings = levels(frame, "setting")
    scenarios = levels(frame, "scenario")
    colours = _colours(settings)
    figure = _new_figure(max(7.0, 0.7 * len(scenarios) + 2.0), 2.4 * len(columns) + 0.6)
    grid = figure.subplots(len(columns), 1, squeeze=False, sharex=True)
    for index, column in enumerate(columns):
        axes = grid[index][0]
        _grouped_bars(
            axes,
            frame,
            column,
            "scenario",
            "setting",
            scenarios,
            settings,
            colours,
            dots=True,
            mean_lines=True,
        )
        axes.set_ylabel(metric(column).label)
    grid[-1][0].set_xlabel("scenario")
    _outside_legend(figure, grid[0][0])
    figure.suptitle(title)
    return _save(figure, path, dpi)


def _figure_heatmap(
    frame: pd.DataFrame, columns: Sequence[str], title: str, path: Path, dpi: int
) -> Path:
    """Thesis Figs. 13b/14b: mean per scenario (columns) for each metric and setting (rows)."""
    import numpy as np

    settings = levels(frame, "setting")
    scenarios = levels(frame, "scenario")
    setting_keys = frame["setting"].astype(str)
    scenario_keys = frame["scenario"].astype(str)
    labels, values = [], []
    for column in columns:
        for setting in settings:
            labels.append(f"{metric(column).label} · {setting}")
            values.append(
                [
                    frame.loc[(setting_keys == setting) & (scenario_keys == scenario), column]
                    .astype(float)
                    .mean()
                    for scenario in scenarios
                ]
            )
    grid_values = np.ma.masked_invalid(np.array(values, dtype=float))
    figure = _new_figure(max(6.0, 0.6 * len(scenarios) + 2.5), 0.42 * len(labels) + 1.3)
    axes = figure.subplots()
    image = axes.imshow(grid_values, cmap="viridis", vmin=0.0, vmax=1.0, aspect="auto")
    for row in range(len(labels)):
        for col in range(len(scenarios)):
            value = values[row][col]
            if math.isnan(value):
                continue
            axes.text(
                col,
                row,
                f"{value:.2f}",
                ha="center",
                va="center",
                fontsize=8,
                color="black" if value > 0.6 else "white",
            )
    axes.set_xticks(range(len(scenarios)))
    axes.set_xticklabels(scenarios)
    axes.set_yticks(range(len(labels)))
    axes.set_yticklabels(labels)
    axes.set_xlabel("scenario")
    figure.colorbar(image, ax=axes, fraction=0.04, pad=0.02)
    axes.set_title(title)
    return _save(figure, path, dpi)


def _figure_comparison(frames: Sequence[tuple[str, pd.DataFrame]], path: Path, dpi: int) -> Path:
    """Rates of each result set side by side, one panel per setting (and all trials)."""
    import pandas as pd

    rates = [*CONTROL_METRICS, *VISION_METRICS]
    labels = [label for label, _ in frames]
    colours = dict(zip(labels, (*_SETTING_COLOURS.values(), *_OTHER_COLOURS), strict=False))
    shared = set(levels(frames[0][1], "setting"))
    for _, frame in frames[1:]:
        shared &= set(levels(frame, "setting"))
    scopes = [level for level in levels(frames[0][1], "setting") if level in shared] + ["all"]
    long_rows: list[dict[str, object]] = []
    for label, frame in frames:
        for scope in scopes:
            part = frame if scope == "all" else frame[frame["setting"].astype(str) == scope]
            for column in rates:
                long_rows.extend(
                    {"source": label, "scope": scope, "metric": column, "value": value}
                    for value in part[column]
                )
    long = pd.DataFrame(long_rows)
    figure = _new_figure(max(7.0, 3.4 * len(scopes)), 3.4)
    grid = figure.subplots(1, len(scopes), squeeze=False)
    metric_names = [metric(column).label for column in rates]
    long["metric"] = long["metric"].map(lambda column: metric(column).label)
    for index, scope in enumerate(scopes):
        axes = grid[0][index]
        _grouped_bars(
            axes,
            long[long["scope"] == scope],
            "value",
            "metric",
            "source",
            metric_names,
            labels,
            colours,
        )
        axes.set_ylim(0, 1.12)
        axes.set_title(scope)
        axes.tick_params(axis="x", labelrotation=30)
    _outside_legend(figure, grid[0][0])
    figure.suptitle("Comparison of result sets (mean, 95% CI)")
    return _save(figure, path, dpi)


# --- the report ----------------------------------------------------------------------


def _section(
    document: _Document,
    label: str,
    frame: pd.DataFrame,
    analysis: Analysis,
    figure_dir: Path | None,
    stem: str,
    dpi: int,
    alpha: float,
) -> None:
    settings = ", ".join(levels(frame, "setting"))
    document.heading(2, label)
    facts = f"{analysis.n} trials; settings: {settings}."
    if "planner" in frame and frame["planner"].notna().any():
        facts += f" Planners: {', '.join(levels(frame, 'planner'))}."
    document.paragraph(facts)

    document.heading(3, "Metrics by setting")
    document.table(_summary_table(analysis.by_setting, "Mean ± half width of the 95% CI"))
    if figure_dir is not None:
        document.figure(
            _figure_by_setting(frame, figure_dir / f"{stem}-setting.png", dpi),
            "Mean per setting; error bars: 95% CI (thesis Fig. 12).",
        )

    document.heading(3, "Metrics by setting and task type")
    document.table(_summary_table(analysis.by_task_type, "Mean ± half width of the 95% CI"))
    if figure_dir is not None:
        document.figure(
            _figure_by_task_type(frame, figure_dir / f"{stem}-task-type.png", dpi),
            "Mean per task type and setting; error bars: 95% CI.",
        )
        document.figure(
            _figure_by_specificity(frame, figure_dir / f"{stem}-specificity.png", dpi),
            "Tries, TSG and TSE per task type for general and scene-specific instructions; "
            "dots: trials; dotted lines: mean over all task types (thesis Fig. 15).",
        )

    document.heading(3, "Metrics by scenario")
    task_of = (
        frame.assign(_s=frame["setting"].astype(str), _c=frame["scenario"].astype(str))
        .groupby(["_s", "_c"])["task_type"]
        .agg(lambda values: ",".join(task_letter(str(v)) for v in sorted(set(values))))
    )
    task_types = [task_of.loc[row.group] for row in analysis.by_scenario.rows]
    document.table(
        _summary_table(analysis.by_scenario, "Mean ± half width of the 95% CI", task_types)
    )
    if figure_dir is not None:
        document.figure(
            _figure_by_scenario(
                frame,
                CONTROL_METRICS,
                "TSE, EI and TSG by scenario",
                figure_dir / f"{stem}-scenario-control.png",
                dpi,
            ),
            "Mean per scenario with the trials as dots, 95% CI, dotted lines: mean over "
            "all scenarios (thesis Fig. 13a).",
        )
        document.figure(
            _figure_heatmap(
                frame,
                CONTROL_METRICS,
                "TSE, EI and TSG by scenario and setting",
                figure_dir / f"{stem}-heatmap-control.png",
                dpi,
            ),
            "Mean per scenario and setting (thesis Fig. 13b).",
        )
        document.figure(
            _figure_by_scenario(
                frame,
                VISION_METRICS,
                "Precision, recall and F1 by scenario",
                figure_dir / f"{stem}-scenario-vision.png",
                dpi,
            ),
            "Mean per scenario with the trials as dots, 95% CI (thesis Fig. 14a).",
        )
        document.figure(
            _figure_heatmap(
                frame,
                VISION_METRICS,
                "Precision, recall and F1 by scenario and setting",
                figure_dir / f"{stem}-heatmap-vision.png",
                dpi,
            ),
            "Mean per scenario and setting (thesis Fig. 14b).",
        )

    document.heading(3, "ANOVA")
    if analysis.anovas:
        formula = analysis.anovas[0].formula.split("~", 1)[1].strip()
        document.paragraph(
            f"Per metric: OLS of metric ~ {formula}, type II sums of squares (statsmodels "
            f"anova_lm); significant at p < {alpha}."
        )
        document.table(_anova_table(analysis.anovas, alpha))
    for note in analysis.notes:
        document.paragraph(note)

    document.heading(3, "Tukey HSD")
    tukey_tables = _tukey_tables(analysis)
    if tukey_tables:
        document.paragraph(
            "For each factor with a significant ANOVA main effect; mean difference = "
            "mean(Group2) − mean(Group1); family-wise error rate 0.05."
        )
        for table in tukey_tables:
            document.table(table)
    else:
        document.paragraph("No significant main effect: no post-hoc test.")

    t_table = _t_test_table(analysis, alpha)
    if t_table is not None:
        document.heading(3, "t-tests between settings")
        document.table(t_table)


def write_report(
    results: Sequence[tuple[str, pd.DataFrame]],
    out_dir: Path | str,
    *,
    test: TwoSampleTest = "welch",
    figures: bool = True,
    dpi: int = 110,
    alpha: float = ALPHA,
) -> Path:
    """Write report.md and report.html (and figures/) into out_dir; returns report.md.

    ``results``: (label, DataFrame of read_results) per result set; the first is the
    reference of the comparison. ``test``: the two-sample test of the comparison.
    Raises StatsError for an empty result set.
    """
    if not results:
        raise StatsError("no result sets given; pass at least one (label, DataFrame)")
    for label, frame in results:
        if len(frame) == 0:
            raise StatsError(f"result set {label!r} has no trials")
    target = Path(out_dir)
    target.mkdir(parents=True, exist_ok=True)
    figure_dir = target / "figures" if figures else None
    if figure_dir is not None:
        figure_dir.mkdir(exist_ok=True)
        for old in figure_dir.glob("*.png"):
            old.unlink()

    document = _Document()
    title = "LERACS system-validation report"
    document.heading(1, title)
    document.paragraph(
        "Result sets: "
        + "; ".join(f"{label} ({len(frame)} trials)" for label, frame in results)
        + ". Means are shown with the half width of their t-based 95% confidence interval."
    )
    for index, (label, frame) in enumerate(results, start=1):
        analysis = analyse(frame, ANOVA_METRICS, alpha)
        stem = f"{index}-{_slug(label)}"
        _section(document, label, frame, analysis, figure_dir, stem, dpi, alpha)

    if len(results) > 1:
        document.heading(2, "Comparison")
        reference_label, reference = results[0]
        document.paragraph(
            f"Each result set against {reference_label} (A), per metric and setting and over "
            f"all trials; difference = B − A; p from {TEST_NAMES[test]}; significant at "
            f"p < {alpha}."
        )
        for label, frame in results[1:]:
            comparisons = compare(
                reference, frame, (reference_label, label), tuple(METRIC_BY_COLUMN), test
            )
            document.table(_comparison_table(comparisons, alpha))
        if figure_dir is not None:
            document.figure(
                _figure_comparison(results, figure_dir / "comparison.png", dpi),
                "Rates of each result set side by side; error bars: 95% CI.",
            )

    markdown_path = target / "report.md"
    markdown_path.write_text(document.markdown(target), encoding="utf-8")
    (target / "report.html").write_text(document.html(title), encoding="utf-8")
    return markdown_path

"""The figures of the reports (matplotlib, Agg): grouped bars with 95% CI as in thesis
Figs. 12-15, heatmaps per scenario, comparisons of result sets."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from leracs.experiments.report.document import (
    _metric_heading,
    task_letter,
)
from leracs.experiments.report.tables import (
    CONTROL_METRICS,
    VISION_METRICS,
)
from leracs.experiments.stats import (
    METRIC_BY_COLUMN,
    levels,
    mean_ci,
    metric,
)

if TYPE_CHECKING:
    import pandas as pd
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure


_SETTING_COLOURS: dict[str, str] = {"simple": "#4c72b0", "complex": "#dd8452"}
_OTHER_COLOURS: tuple[str, ...] = ("#55a868", "#c44e52", "#8172b3", "#937860", "#da8bc3")
_CI_COLOUR = "#555555"

# --- figures -------------------------------------------------------------------------


def new_figure(width_in: float, height_in: float) -> Figure:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    figure = Figure(figsize=(width_in, height_in), layout="constrained")
    FigureCanvasAgg(figure)
    return figure


def save_figure(figure: Figure, path: Path, dpi: int) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, dpi=dpi, format="png")
    return path


def outside_legend(figure: Figure, axes: Axes) -> None:
    handles, labels = axes.get_legend_handles_labels()
    if handles:
        figure.legend(handles, labels, loc="outside right upper", fontsize=8, frameon=False)


def save_with_legend(figure: Figure, legend_from: Axes, title: str, path: Path, dpi: int) -> Path:
    """Save *figure* as PNG under *title*, with the legend of *legend_from* outside the plots."""
    outside_legend(figure, legend_from)
    figure.suptitle(title)
    return save_figure(figure, path, dpi)


def colours_for(names: Sequence[str]) -> dict[str, str]:
    colours = {}
    spare = iter(_OTHER_COLOURS * (1 + len(names) // len(_OTHER_COLOURS)))
    for name in names:
        colours[name] = _SETTING_COLOURS.get(name) or next(spare)
    return colours


@dataclass(frozen=True)
class Bars:
    """How :func:`grouped_bars` groups the rows: a group of bars at each level of
    *x_column*, in it a bar per level of *hue_column* coloured by *colours* (by hue), or by
    *x_colours* (by x level) where given."""

    x_column: str
    x_levels: Sequence[str]
    hue_column: str
    hue_levels: Sequence[str]
    colours: dict[str, str]
    x_colours: dict[str, str] | None = None


def grouped_bars(
    axes: Axes,
    frame: pd.DataFrame,
    column: str,
    grouping: Bars,
    *,
    dots: bool = False,
    mean_lines: bool = False,
    annotate: bool = False,
) -> None:
    """Bars of the mean of *column* with 95% CI error bars, grouped as *grouping* says;
    optional trial dots, overall mean lines per hue and value labels."""
    import numpy as np

    x_levels, hue_levels, colours = grouping.x_levels, grouping.hue_levels, grouping.colours
    width = 0.8 / max(1, len(hue_levels))
    x_keys = frame[grouping.x_column].astype(str)
    hue_keys = frame[grouping.hue_column].astype(str)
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
            color=[grouping.x_colours[level] for level in x_levels] if grouping.x_colours else colours[hue],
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
        [task_letter(level) if grouping.x_column == "task_type" else level for level in x_levels]
    )
    axes.grid(axis="y", alpha=0.3, zorder=0)
    if column in METRIC_BY_COLUMN and metric(column).is_rate:
        axes.set_ylim(0, 1.12)


def _figure_by_setting(frame: pd.DataFrame, path: Path, dpi: int) -> Path:
    """Thesis Fig. 12: mean of each metric per setting with 95% CI."""
    settings = levels(frame, "setting")
    colours = colours_for(settings)
    figure = new_figure(9, 5.2)
    grid = figure.subplots(2, 3, squeeze=False)
    frame = frame.assign(_all="all")
    bars = Bars("setting", settings, "_all", ["all"], {"all": "grey"}, x_colours=colours)
    for row, columns in enumerate((CONTROL_METRICS, VISION_METRICS)):
        for col, column in enumerate(columns):
            axes = grid[row][col]
            grouped_bars(axes, frame, column, bars, annotate=True)
            axes.set_title(metric(column).label)
    figure.suptitle("Metrics by setting (mean, 95% CI)")
    return save_figure(figure, path, dpi)


def _figure_by_task_type(frame: pd.DataFrame, path: Path, dpi: int) -> Path:
    """Each metric per task type, bars per setting, 95% CI error bars."""
    settings = levels(frame, "setting")
    bars = Bars("task_type", levels(frame, "task_type"), "setting", settings, colours_for(settings))
    columns = [*CONTROL_METRICS, *VISION_METRICS, "tries", "exec_time_s"]
    figure = new_figure(12, 5.6)
    grid = figure.subplots(2, 4, squeeze=False)
    for index, column in enumerate(columns):
        axes = grid[index // 4][index % 4]
        grouped_bars(axes, frame, column, bars)
        axes.set_title(_metric_heading(column))
        axes.set_xlabel("task type")
    return save_with_legend(figure, grid[0][0], "Metrics by task type and setting (mean, 95% CI)", path, dpi)


def _figure_by_specificity(frame: pd.DataFrame, path: Path, dpi: int) -> Path | None:
    """Thesis Fig. 15: tries, TSG and TSE by task type, general vs scene-specific."""
    if "specificity" not in frame or frame["specificity"].isna().all():
        return None
    kinds = levels(frame, "specificity")
    settings = levels(frame, "setting")
    colours = dict(zip(kinds, ("#8da0cb", "#fc8d62", *_OTHER_COLOURS), strict=False))
    bars = Bars("task_type", levels(frame, "task_type"), "specificity", kinds, colours)
    figure = new_figure(10, 2.9 * len(settings) + 0.4)
    grid = figure.subplots(len(settings), 3, squeeze=False)
    for row, setting in enumerate(settings):
        part = frame[frame["setting"].astype(str) == setting]
        for col, column in enumerate(("tries", "tsg", "tse")):
            axes = grid[row][col]
            grouped_bars(axes, part, column, bars, dots=True, mean_lines=True)
            axes.set_title(f"{metric(column).label} — {setting}")
            axes.set_xlabel("task type")
    title = "Tries, TSG and TSE by task type: general vs scene-specific instructions"
    return save_with_legend(figure, grid[0][0], title, path, dpi)


def _figure_by_scenario(
    frame: pd.DataFrame, columns: Sequence[str], title: str, path: Path, dpi: int
) -> Path:
    """Thesis Figs. 13a/14a: per-scenario means with trial dots, 95% CI, overall means."""
    settings = levels(frame, "setting")
    scenarios = levels(frame, "scenario")
    bars = Bars("scenario", scenarios, "setting", settings, colours_for(settings))
    figure = new_figure(max(7.0, 0.7 * len(scenarios) + 2.0), 2.4 * len(columns) + 0.6)
    grid = figure.subplots(len(columns), 1, squeeze=False, sharex=True)
    for index, column in enumerate(columns):
        axes = grid[index][0]
        grouped_bars(axes, frame, column, bars, dots=True, mean_lines=True)
        axes.set_ylabel(metric(column).label)
    grid[-1][0].set_xlabel("scenario")
    return save_with_legend(figure, grid[0][0], title, path, dpi)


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
    figure = new_figure(max(6.0, 0.6 * len(scenarios) + 2.5), 0.42 * len(labels) + 1.3)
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
    return save_figure(figure, path, dpi)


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
    figure = new_figure(max(7.0, 3.4 * len(scopes)), 3.4)
    grid = figure.subplots(1, len(scopes), squeeze=False)
    metric_names = [metric(column).label for column in rates]
    long["metric"] = long["metric"].map(lambda column: metric(column).label)
    bars = Bars("metric", metric_names, "source", labels, colours)
    for index, scope in enumerate(scopes):
        axes = grid[0][index]
        grouped_bars(axes, long[long["scope"] == scope], "value", bars)
        axes.set_ylim(0, 1.12)
        axes.set_title(scope)
        axes.tick_params(axis="x", labelrotation=30)
    return save_with_legend(figure, grid[0][0], "Comparison of result sets (mean, 95% CI)", path, dpi)

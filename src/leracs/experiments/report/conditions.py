"""The validation report's section on conditions: a table per condition beside the
thesis's figures (the means, and where failed trials failed), TSE per task type (a-e)
under each condition, and a figure of TSE, EI and TSG by task type per condition."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from leracs.experiments.report.document import Document, Table, fmt, task_letter
from leracs.experiments.report.figures import Bars, colours_for, grouped_bars, new_figure, save_figure
from leracs.experiments.stats import levels, metric

if TYPE_CHECKING:
    import pandas as pd

#: The thesis's means over both settings (DESIGN.md §3: the mean of simple and complex).
THESIS_MEANS: dict[str, float] = {"tse": 0.93, "ei": 0.8875, "tsg": 0.9475, "tries": 1.66, "f1": 0.759}
STAGES = ("perception", "plan", "execution", "crash")
_METRICS = ("tse", "ei", "tsg", "tries", "f1")


def _conditions(frame: pd.DataFrame) -> list[str]:
    values = frame["condition"].fillna("clean").astype(str)
    seen = list(dict.fromkeys(values))
    return (["clean"] if "clean" in seen else []) + [c for c in seen if c != "clean"]


def _counted(group: pd.DataFrame) -> pd.DataFrame:
    if "excluded" not in group:
        return group
    excluded = group["excluded"].astype(str).str.lower() == "true"
    return group[~excluded]


def condition_summary_table(frame: pd.DataFrame) -> Table:
    header = ["condition", "trials", "TSE", "EI", "TSG", "tries", "F1", *[f"failed: {s}" for s in STAGES], "excluded"]
    rows = [["thesis (real arm)", "100", *(fmt(THESIS_MEANS[m], 3) for m in _METRICS), *([""] * len(STAGES)), ""]]
    for name in _conditions(frame):
        group = frame[frame["condition"].fillna("clean").astype(str) == name]
        counted = _counted(group)
        stage = group["stage"].fillna("").astype(str) if "stage" in group else None
        rows.append(
            [
                name,
                str(len(group)),
                fmt(float(counted["tse"].mean()) if len(counted) else float("nan"), 3),
                *(fmt(float(group[m].mean()), 3) for m in _METRICS[1:]),
                *(str(int((stage == s).sum())) if stage is not None else "" for s in STAGES),
                str(len(group) - len(counted)),
            ]
        )
    return Table(header, rows, "Means per condition (TSE without trials whose object was taken away)")


def task_type_table(frame: pd.DataFrame) -> Table:
    task_types = levels(frame, "task_type")
    header = ["condition", *[f"TSE {task_letter(t)}" for t in task_types]]
    rows = []
    for name in _conditions(frame):
        group = _counted(frame[frame["condition"].fillna("clean").astype(str) == name])
        keys = group["task_type"].astype(str)
        rows.append([name, *(fmt(float(group.loc[keys == t, "tse"].mean()), 2) for t in task_types)])
    return Table(header, rows, "TSE per task type (a-e) under each condition")


def figure_by_condition(frame: pd.DataFrame, path: Path, dpi: int) -> Path:
    """TSE, EI and TSG per task type, a bar per condition, 95% CI error bars."""
    names = _conditions(frame)
    frame = frame.assign(condition=frame["condition"].fillna("clean").astype(str))
    bars = Bars("task_type", levels(frame, "task_type"), "condition", names, colours_for(names))
    figure = new_figure(12, 3.8)
    grid = figure.subplots(1, 3, squeeze=False)
    for index, column in enumerate(("tse", "ei", "tsg")):
        axes = grid[0][index]
        data = _counted(frame) if column == "tse" else frame
        grouped_bars(axes, data, column, bars)
        axes.set_title(metric(column).label)
    grid[0][-1].legend(fontsize=7, loc="lower right")
    figure.suptitle("By task type under each condition (mean, 95% CI)")
    return save_figure(figure, path, dpi)


def conditions_section(document: Document, frame: pd.DataFrame, figure_dir: Path | None, dpi: int) -> None:
    if "condition" not in frame or frame.empty:
        return
    document.heading(2, "Conditions")
    document.paragraph(
        "Each condition runs the same trials (same layouts) in a world with one kind of real-world trouble; "
        "a failed trial records the stage where it failed: perception (the environment stayed wrong or a "
        "marker was not found), plan (no plan was approved) or execution (the arm did not reach the goal)."
    )
    document.table(condition_summary_table(frame))
    document.table(task_type_table(frame))
    if figure_dir is not None:
        document.figure(
            figure_by_condition(frame, figure_dir / "conditions-task-type.png", dpi),
            "TSE, EI and TSG per task type, one bar per condition; error bars: 95% CI.",
        )

"""The persona experiment's report: thesis Table 4 and Fig. 16, with 95% confidence intervals.

Per persona (and per category): environment and task conversion rates (mean of the 0/1
trial outcomes, ± the half width of the t-based 95% CI, as the thesis's Fig. 16 error
bars), usefulness and satisfaction before and after (van der Laan, -2..+2, mean over the
scenarios ± CI), the error count (total, and per kind), and the mean number of tries.
The report says which kind of persona produced the rows (offline profile personas or a
chat model) and puts the thesis's own Table 4 beside ours.

:func:`persona_report_markdown` gives the section for ``leracs report``;
:func:`write_persona_report` writes a stand-alone ``report.md`` with ``figures/`` and
``table4.csv``.
"""

from __future__ import annotations

import csv
import math
import statistics
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from leracs.errors import LeracsError
from leracs.experiments.personas.models import CATEGORY_LABELS, PersonaCategory
from leracs.experiments.personas.rows import PersonaRow, feedback_kind_counts, read_rows
from leracs.experiments.report import Table, fmt, fmt_ci, new_figure
from leracs.experiments.report import markdown_table as shared_markdown_table
from leracs.experiments.stats import MeanCI, mean_ci

if TYPE_CHECKING:
    pass

ERROR_KINDS: dict[str, str] = {
    "errors_plan_misses_goal": "plan approved that misses the goal",
    "errors_feedback_breaks": "feedback that broke a correct result",
    "errors_instruction_contradicts": "instruction that contradicts the goal",
    "errors_env_approved_wrong": "environment approved that differs from the table",
}

#: Thesis Table 4: persona -> (env conv, task conv, U pre, U post, S pre, S post, errors).
THESIS_TABLE4: tuple[tuple[str, str, tuple[float, float, float, float, float, float, int]], ...] = (
    ("(1) Malik Johnson", "saboteur", (0.5862, 0.5714, 0.6, 0.8, -0.75, 0.75, 7)),
    ("(2) Chloe Graham", "child", (0.6957, 0.5926, 2.0, 1.8, 2.0, 1.8, 8)),
    ("(3) Ryan Patel", "technician_expert", (0.7037, 0.6429, 1.8, 1.6, 1.5, 2.0, 3)),
    ("(4) Sara Thompson", "technician_newcomer", (0.7500, 0.6207, 1.6, 1.4, 1.5, 1.8, 4)),
    ("(5) Brandon Lee", "average", (0.7200, 0.6296, 1.6, 1.6, 1.5, 2.0, 5)),
)


class PersonaReportError(LeracsError):
    """Rows a report cannot be made from."""


@dataclass(frozen=True)
class PersonaSummary:
    """One line of Table 4: a persona (or a category, or all)."""

    key: str
    label: str
    category: str
    kinds: tuple[str, ...]
    trials: int
    env: MeanCI
    task: MeanCI
    usefulness_before: MeanCI
    usefulness_after: MeanCI
    satisfaction_before: MeanCI
    satisfaction_after: MeanCI
    tries: MeanCI
    errors: int
    errors_per_trial: MeanCI
    error_kinds: dict[str, int] = field(default_factory=dict)
    failed: int = 0
    #: plans shown until the approved one, and the share of trials whose first plan was approved and right
    plan_tries: MeanCI = field(default_factory=lambda: mean_ci([]))
    first_plan: MeanCI = field(default_factory=lambda: mean_ci([]))
    #: how often each kind of turn on a plan was given (approve, answer, destination, ..., restate, other)
    feedback_kinds: dict[str, int] = field(default_factory=dict)


def _values(rows: Sequence[PersonaRow], column: str) -> list[float]:
    out = []
    for row in rows:
        value = getattr(row, column)
        if value is not None and not (isinstance(value, float) and math.isnan(value)):
            out.append(float(value))
    return out


def _summary(key: str, label: str, category: str, rows: Sequence[PersonaRow]) -> PersonaSummary:
    ran = [r for r in rows if not r.failed]
    return PersonaSummary(
        key=key,
        label=label,
        category=category,
        kinds=tuple(sorted({r.persona_kind for r in rows})),
        trials=len(ran),
        env=mean_ci(_values(ran, "env_conversion")),
        task=mean_ci(_values(ran, "task_conversion")),
        usefulness_before=mean_ci(_values(ran, "usefulness_before")),
        usefulness_after=mean_ci(_values(ran, "usefulness_after")),
        satisfaction_before=mean_ci(_values(ran, "satisfaction_before")),
        satisfaction_after=mean_ci(_values(ran, "satisfaction_after")),
        tries=mean_ci(_values(ran, "tries")),
        errors=sum(r.errors for r in ran),
        errors_per_trial=mean_ci(_values(ran, "errors")),
        error_kinds={k: sum(int(getattr(r, k)) for r in ran) for k in ERROR_KINDS},
        failed=len(rows) - len(ran),
        plan_tries=mean_ci(_values(ran, "plan_tries")),
        first_plan=mean_ci(_values(ran, "first_plan")),
        feedback_kinds=feedback_kind_counts(ran),
    )


def _label(category: str) -> str:
    """The thesis's name of a category value ("" stays "")."""
    known = {c.value: c for c in PersonaCategory}
    return CATEGORY_LABELS[known[category]] if category in known else category


def _category_order(category: str) -> int:
    values = [c.value for c in PersonaCategory]
    return values.index(category) if category in values else len(values)


def summarize_personas(rows: Sequence[PersonaRow]) -> list[PersonaSummary]:
    """One summary per persona, in persona id order."""
    if not rows:
        raise PersonaReportError("no persona rows to summarise")
    by_persona: dict[str, list[PersonaRow]] = {}
    for row in rows:
        by_persona.setdefault(row.persona_id, []).append(row)
    out = []
    for persona_id in sorted(by_persona, key=lambda k: (int(k) if k.isdigit() else 10**9, k)):
        mine = by_persona[persona_id]
        first = mine[0]
        number = int(persona_id) if persona_id.isdigit() else persona_id
        out.append(_summary(persona_id, f"({number}) {first.persona_name}", first.category, mine))
    return out


def summarize_categories(rows: Sequence[PersonaRow]) -> list[PersonaSummary]:
    """One summary per persona category (thesis order), then one over all rows."""
    if not rows:
        raise PersonaReportError("no persona rows to summarise")
    categories = sorted({r.category for r in rows}, key=_category_order)
    out = []
    for category in categories:
        out.append(_summary(category, _label(category), category, [r for r in rows if r.category == category]))
    out.append(_summary("all", "all personas", "", list(rows)))
    return out


# ---- tables ---------------------------------------------------------------------------------------
TABLE4_HEADER: tuple[str, ...] = (
    "Persona",
    "Type",
    "Trials",
    "Conversion rate of environment generation",
    "Conversion rate of task generation",
    "Usefulness (pre)",
    "Usefulness (post)",
    "Satisfaction (pre)",
    "Satisfaction (post)",
    "Error count",
    "Tries",
)


def _pct(value: MeanCI) -> str:
    if math.isnan(value.mean):
        return "n/a"
    if math.isnan(value.half_width):
        return f"{value.mean:.2%}"
    return f"{value.mean:.2%} ± {value.half_width:.2f}"


def _ci(value: MeanCI, digits: int = 2) -> str:
    return fmt_ci(value.mean, value.half_width, digits)


def table4_rows(summaries: Sequence[PersonaSummary], *, with_type: bool = True) -> list[list[str]]:
    """Table 4 as text cells (conversion as % ± CI half width, scores ± CI); without the
    type column when *with_type* is False (rows that are types already)."""
    out = []
    for s in summaries:
        out.append(
            [
                s.label,
                *([_label(s.category)] if with_type else []),
                str(s.trials),
                _pct(s.env),
                _pct(s.task),
                _ci(s.usefulness_before),
                _ci(s.usefulness_after),
                _ci(s.satisfaction_before),
                _ci(s.satisfaction_after),
                f"{s.errors} ({fmt(s.errors_per_trial.mean, 2)}/trial)",
                _ci(s.tries),
            ]
        )
    return out


def markdown_table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    """A Markdown table in the report's shared format (first column text, the rest numbers)."""
    return shared_markdown_table(Table(header, rows))


def _thesis_table() -> str:
    rows = [
        [name, CATEGORY_LABELS[PersonaCategory(cat)], f"{v[0]:.2%}", f"{v[1]:.2%}", fmt(v[2], 2), fmt(v[3], 2),
         fmt(v[4], 2), fmt(v[5], 2), str(v[6])]
        for name, cat, v in THESIS_TABLE4
    ]
    header = [h for h in TABLE4_HEADER if h not in ("Trials", "Tries")]
    return markdown_table(header, rows)


def _error_table(summaries: Sequence[PersonaSummary]) -> str:
    header = ["Persona", *ERROR_KINDS.values(), "total"]
    rows = [[s.label, *(str(s.error_kinds.get(k, 0)) for k in ERROR_KINDS), str(s.errors)] for s in summaries]
    return markdown_table(header, rows)


def _feedback_table(summaries: Sequence[PersonaSummary]) -> str:
    kinds = sorted({k for s in summaries for k in s.feedback_kinds})
    header = ["Persona type", "Plan tries", "First plan right", *kinds]
    rows = [
        [s.label, _ci(s.plan_tries), _pct(s.first_plan), *(str(s.feedback_kinds.get(k, 0)) for k in kinds)]
        for s in summaries
    ]
    return markdown_table(header, rows)


# ---- figures ----------------------------------------------------------------------------------
_ENV_COLOUR, _TASK_COLOUR, _CI_COLOUR = "#4c72b0", "#dd8452", "#555555"


def _error(value: MeanCI) -> float:
    return 0.0 if math.isnan(value.half_width) else value.half_width


def figure16(summaries: Sequence[PersonaSummary], path: Path, dpi: int = 110) -> Path:
    """Thesis Fig. 16: environment and task conversion per persona, 95% CI error bars, dotted means."""
    import numpy as np

    figure = new_figure(max(6.0, 1.3 * len(summaries) + 2), 4.2)
    axes = figure.subplots()
    x = np.arange(len(summaries))
    width = 0.38
    for offset, attribute, colour, name in (
        (-width / 2, "env", _ENV_COLOUR, "environment generation"),
        (width / 2, "task", _TASK_COLOUR, "task generation"),
    ):
        values = [getattr(s, attribute) for s in summaries]
        means = [0.0 if math.isnan(v.mean) else v.mean for v in values]
        bars = axes.bar(x + offset, means, width * 0.95, yerr=[_error(v) for v in values], color=colour,
                        ecolor=_CI_COLOUR, capsize=3, label=name, zorder=2)
        for bar, value in zip(bars, means, strict=True):
            axes.annotate(f"{value:.0%}", (bar.get_x() + bar.get_width() / 2, value / 2), ha="center",
                          va="center", color="white", fontsize=8, fontweight="bold")
        overall = [m for m, v in zip(means, values, strict=True) if v.n]
        if overall:
            axes.axhline(statistics.fmean(overall), color=colour, linestyle=":", linewidth=1.2, zorder=1)
    axes.set_xticks(x)
    axes.set_xticklabels([s.label for s in summaries], rotation=20, ha="right", fontsize=8)
    axes.set_ylim(0, 1.15)
    axes.set_ylabel("conversion rate")
    axes.set_title("Conversion rate per persona (95% CI; dotted: mean)", fontsize=10)
    axes.grid(axis="y", alpha=0.3, zorder=0)
    axes.legend(fontsize=8, loc="lower right")
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, dpi=dpi, format="png")
    return path


def acceptance_figure(summaries: Sequence[PersonaSummary], path: Path, dpi: int = 110) -> Path:
    """Usefulness and satisfaction before and after per persona (95% CI), and errors by kind."""
    import numpy as np

    figure = new_figure(max(7.0, 1.6 * len(summaries) + 2), 5.0)
    left, right = figure.subplots(1, 2, width_ratios=(3, 2))
    x = np.arange(len(summaries))
    width = 0.2
    series = (
        ("usefulness_before", "usefulness (pre)", "#9ecae1"),
        ("usefulness_after", "usefulness (post)", "#3182bd"),
        ("satisfaction_before", "satisfaction (pre)", "#fdae6b"),
        ("satisfaction_after", "satisfaction (post)", "#e6550d"),
    )
    for index, (attribute, name, colour) in enumerate(series):
        values = [getattr(s, attribute) for s in summaries]
        means = [0.0 if math.isnan(v.mean) else v.mean for v in values]
        left.bar(x + (index - 1.5) * width, means, width * 0.95, yerr=[_error(v) for v in values], color=colour,
                 ecolor=_CI_COLOUR, capsize=2, label=name, zorder=2)
    left.axhline(0, color="black", linewidth=0.6)
    left.set_ylim(-2.2, 2.4)
    left.set_xticks(x)
    left.set_xticklabels([s.label for s in summaries], rotation=20, ha="right", fontsize=8)
    left.set_title("van der Laan scale (-2..+2, 95% CI)", fontsize=10)
    left.grid(axis="y", alpha=0.3, zorder=0)
    left.legend(fontsize=7, loc="lower left", ncols=2)
    bottom = np.zeros(len(summaries))
    for kind, colour in zip(ERROR_KINDS, ("#c44e52", "#8172b3", "#937860", "#55a868"), strict=True):
        counts = np.array([s.error_kinds.get(kind, 0) for s in summaries], float)
        right.bar(x, counts, 0.6, bottom=bottom, color=colour, label=ERROR_KINDS[kind], zorder=2)
        bottom += counts
    right.set_xticks(x)
    right.set_xticklabels([s.label for s in summaries], rotation=20, ha="right", fontsize=8)
    right.set_title("Errors by kind", fontsize=10)
    right.grid(axis="y", alpha=0.3, zorder=0)
    right.legend(fontsize=6, loc="upper center", bbox_to_anchor=(0.5, -0.3), ncols=1, frameon=False)
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, dpi=dpi, format="png")
    return path


# ---- the report -------------------------------------------------------------------------------
def _kinds_text(rows: Sequence[PersonaRow]) -> str:
    kinds = sorted({r.persona_kind for r in rows})
    described = [
        "offline profile personas (no LLM; recorded and composed instructions, behaviour per category)"
        if k == "profile"
        else f"personas played by the chat model {k.removeprefix('chat:')}"
        for k in kinds
    ]
    return "; ".join(described)


def persona_report_markdown(
    rows: Sequence[PersonaRow],
    figure_dir: Path | None = None,
    *,
    relative_to: Path | None = None,
    heading_level: int = 2,
    dpi: int = 110,
    stem: str = "personas",
) -> str:
    """The persona section (Markdown): who produced it, Table 4 per persona and per category,
    errors by kind, the thesis's Table 4, and Fig. 16 (written into *figure_dir*, linked
    relative to *relative_to*)."""
    personas = summarize_personas(rows)
    categories = summarize_categories(rows)
    h = "#" * heading_level
    settings = ", ".join(sorted({r.setting for r in rows}))
    planners = ", ".join(sorted({r.planner for r in rows if r.planner})) or "n/a"
    failed = sum(r.failed for r in rows)
    parts = [
        f"{h} AI persona experiment",
        f"Produced by {_kinds_text(rows)}; planner {planners}; settings {settings}; "
        f"{len(rows) - failed} trials ({len(personas)} personas)"
        + (f", {failed} trials failed and are left out" if failed else "")
        + ". Conversion rates are the share of trials whose approved environment agrees with the table "
        "(environment) and whose approved plan reaches the scenario's goal (task), shown with the half width "
        "of the t-based 95% confidence interval; usefulness and satisfaction are van der Laan scores "
        "(-2..+2, items 3, 6, 8 mirrored), mean over the scenarios.",
        f"{h}# Table 4: per persona",
        markdown_table(TABLE4_HEADER, table4_rows(personas)),
        f"{h}# Per persona type",
        markdown_table(
            ["Persona type", *TABLE4_HEADER[2:]], table4_rows(categories, with_type=False)
        ),
        f"{h}# Errors by kind",
        _error_table(personas),
        f"{h}# Turns on the plans by kind",
        "Plan tries are the plans shown until the approved one; the first plan is right when it was approved "
        "and reaches the goal. Each column counts the personas' turns on a plan of that kind: approve, a short "
        "answer or edit (answer, destination, object, reverse, add, remove), the goal said again (restate), "
        "or words the persona does not classify (other).",
        _feedback_table(categories),
        f"{h}# The thesis's Table 4 (ChatGPT-4o personas, both settings)",
        _thesis_table(),
    ]
    if figure_dir is not None:
        base = relative_to or figure_dir.parent
        fig16 = figure16(personas, figure_dir / f"{stem}_fig16_conversion.png", dpi)
        accept = acceptance_figure(personas, figure_dir / f"{stem}_acceptance_errors.png", dpi)
        parts += [
            f"{h}# Fig. 16: conversion rate per persona",
            f"![Conversion rates per persona]({_relative(fig16, base)})",
            f"![Acceptance and errors per persona]({_relative(accept, base)})",
        ]
    return "\n\n".join(parts) + "\n"


def _relative(path: Path, base: Path) -> str:
    try:
        return str(path.resolve().relative_to(base.resolve()))
    except ValueError:
        return str(path)


def write_table4_csv(summaries: Sequence[PersonaSummary], path: Path) -> Path:
    """Table 4 as numbers (means and CI half widths) for other tools."""
    path.parent.mkdir(parents=True, exist_ok=True)
    names = ("env", "task", "usefulness_before", "usefulness_after", "satisfaction_before", "satisfaction_after",
             "tries", "errors_per_trial")
    with path.open("w", encoding="utf-8", newline="") as handle:
        writer = csv.writer(handle)
        columns = [f"{n}{suffix}" for n in names for suffix in ("", "_ci")]
        writer.writerow(["key", "label", "category", "trials", "errors", *columns])
        for s in summaries:
            cells: list[object] = [s.key, s.label, s.category, s.trials, s.errors]
            for n in names:
                value: MeanCI = getattr(s, n)
                cells += [value.mean, value.half_width]
            writer.writerow(cells)
    return path


def write_persona_report(
    rows: Sequence[PersonaRow] | Path, out_dir: Path, *, figures: bool = True, dpi: int = 110
) -> Path:
    """Write ``report.md``, ``table4.csv`` and ``figures/`` into *out_dir*; returns report.md."""
    data = read_rows(rows) if isinstance(rows, Path) else list(rows)
    if not data:
        raise PersonaReportError("no persona rows: nothing to report")
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    body = persona_report_markdown(
        data, out_dir / "figures" if figures else None, relative_to=out_dir, heading_level=1, dpi=dpi
    )
    write_table4_csv(summarize_personas(data) + summarize_categories(data), out_dir / "table4.csv")
    path = out_dir / "report.md"
    path.write_text(body, encoding="utf-8")
    return path

"""The validation report put together: a section per result set, a comparison, a table
per condition; :func:`write_report` writes ``report.md`` and ``report.html``."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from leracs.experiments.report.conditions import conditions_section
from leracs.experiments.report.document import (
    Document,
    Table,
    _slug,
    task_letter,
)
from leracs.experiments.report.figures import (
    _figure_by_scenario,
    _figure_by_setting,
    _figure_by_specificity,
    _figure_by_task_type,
    _figure_comparison,
    _figure_heatmap,
)
from leracs.experiments.report.tables import (
    CONTROL_METRICS,
    TEST_NAMES,
    VISION_METRICS,
    _anova_table,
    _comparison_table,
    _summary_table,
    _t_test_table,
    _tukey_tables,
)
from leracs.experiments.stats import (
    ALPHA,
    ANOVA_METRICS,
    METRIC_BY_COLUMN,
    Analysis,
    StatsError,
    TwoSampleTest,
    analyse,
    compare,
    levels,
)

if TYPE_CHECKING:
    import pandas as pd


# --- the report ----------------------------------------------------------------------
_CI = "Mean ± half width of the 95% CI"


def _metrics(
    document: Document,
    title: str,
    table: Table,
    figure_dir: Path | None,
    figures: Sequence[tuple[str, Callable[[Path], Path | None], str]],
) -> None:
    """A table of metrics under *title*, then (when figures are drawn) each figure: its
    file name in *figure_dir*, how to draw it at a path, and its caption."""
    document.heading(3, title)
    document.table(table)
    if figure_dir is not None:
        for name, draw, caption in figures:
            document.figure(draw(figure_dir / name), caption)


def _section(
    document: Document,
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

    def draw(make: Callable[..., Path | None], *args: object) -> Callable[[Path], Path | None]:
        return lambda path: make(frame, *args, path, dpi)

    _metrics(
        document,
        "Metrics by setting",
        _summary_table(analysis.by_setting, _CI),
        figure_dir,
        [(f"{stem}-setting.png", draw(_figure_by_setting), "Mean per setting; error bars: 95% CI (thesis Fig. 12).")],
    )
    _metrics(
        document,
        "Metrics by setting and task type",
        _summary_table(analysis.by_task_type, _CI),
        figure_dir,
        [
            (
                f"{stem}-task-type.png",
                draw(_figure_by_task_type),
                "Mean per task type and setting; error bars: 95% CI.",
            ),
            (
                f"{stem}-specificity.png",
                draw(_figure_by_specificity),
                "Tries, TSG and TSE per task type for general and scene-specific instructions; "
                "dots: trials; dotted lines: mean over all task types (thesis Fig. 15).",
            ),
        ],
    )
    task_of = (
        frame.assign(_s=frame["setting"].astype(str), _c=frame["scenario"].astype(str))
        .groupby(["_s", "_c"])["task_type"]
        .agg(lambda values: ",".join(task_letter(str(v)) for v in sorted(set(values))))
    )
    task_types = [task_of.loc[row.group] for row in analysis.by_scenario.rows]
    # The metric groups drawn per scenario: name, columns, file key, note of the scenario figure, thesis figure.
    groups = (
        ("TSE, EI and TSG", CONTROL_METRICS, "control", ", dotted lines: mean over all scenarios", 13),
        ("Precision, recall and F1", VISION_METRICS, "vision", "", 14),
    )
    figures: list[tuple[str, Callable[[Path], Path | None], str]] = []
    for words, columns, key, note, number in groups:
        figures.append(
            (
                f"{stem}-scenario-{key}.png",
                draw(_figure_by_scenario, columns, f"{words} by scenario"),
                f"Mean per scenario with the trials as dots, 95% CI{note} (thesis Fig. {number}a).",
            )
        )
        figures.append(
            (
                f"{stem}-heatmap-{key}.png",
                draw(_figure_heatmap, columns, f"{words} by scenario and setting"),
                f"Mean per scenario and setting (thesis Fig. {number}b).",
            )
        )
    by_scenario = _summary_table(analysis.by_scenario, _CI, task_types)
    _metrics(document, "Metrics by scenario", by_scenario, figure_dir, figures)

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
    conditions: pd.DataFrame | None = None,
) -> Path:
    """Write report.md and report.html (and figures/) into out_dir; returns report.md.

    ``results``: (label, DataFrame of read_results) per result set; the first is the
    reference of the comparison. ``test``: the two-sample test of the comparison.
    ``conditions``: the rows of a run under several conditions (a ``condition`` column),
    reported in a section of their own.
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

    document = Document()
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

    if conditions is not None:
        conditions_section(document, conditions, figure_dir, dpi)

    markdown_path = target / "report.md"
    markdown_path.write_text(document.markdown(target), encoding="utf-8")
    (target / "report.html").write_text(document.html(title), encoding="utf-8")
    return markdown_path

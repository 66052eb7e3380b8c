"""``leracs report RESULTS.csv [MORE.csv ...] --out DIR``: statistics and report.

Reads result files (ours or the thesis's published CSV), prints the ANOVA table of each
and writes report.md, report.html and figures/ into DIR. With several files the report
compares each against the first. A missing or malformed file gives one line on stderr
and exit status 2.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, cast

import typer

from leracs.errors import LeracsError

#: A stand-alone app with this one command (``python -m``-free testing); the ``leracs``
#: command adds it through :func:`register`.
app = typer.Typer(add_completion=False, pretty_exceptions_enable=False, rich_markup_mode=None)


def _labels(paths: list[Path]) -> list[str]:
    """File stems, made unique with their folder name or a number when they repeat."""
    labels: list[str] = []
    for path in paths:
        label = path.stem
        if sum(other.stem == path.stem for other in paths) > 1:
            label = f"{path.parent.name}/{path.stem}" if path.parent.name else path.stem
        while label in labels:
            label = f"{label} ({len(labels) + 1})"
        labels.append(label)
    return labels


@app.command()
def report(
    results: Annotated[
        list[Path],
        typer.Argument(help="result CSV files; the first is the comparison's reference"),
    ],
    out: Annotated[
        Path, typer.Option("--out", "-o", help="folder for report.md, report.html, figures/")
    ] = Path("out/report"),
    test: Annotated[
        str, typer.Option("--test", help="two-sample test of the comparison: welch, mannwhitney")
    ] = "welch",
    figures: Annotated[bool, typer.Option("--figures/--no-figures", help="draw figures")] = True,
) -> None:
    """Print the ANOVA of each results file and write the report (Markdown and HTML)."""
    from leracs.experiments.stats import TWO_SAMPLE_TESTS, TwoSampleTest

    def fail(message: str) -> typer.Exit:
        typer.echo(f"leracs: {message}", err=True)
        return typer.Exit(2)

    if test not in TWO_SAMPLE_TESTS:
        raise fail(f"unknown test {test!r}; known: {', '.join(TWO_SAMPLE_TESTS)}")
    for path in results:
        if not path.is_file():
            raise fail(f"results file not found: {path}")
    persona_files = [path for path in results if _is_persona_file(path)]
    results = [path for path in results if path not in persona_files]
    try:
        for path in persona_files:
            from leracs.experiments.personas.report import write_persona_report

            written = write_persona_report(path, out / "personas" / path.stem)
            typer.echo(f"persona report of {path} written to {written}")
        if not results:
            return
        from leracs.experiments.report import anova_text, write_report
        from leracs.experiments.results import read_results
        from leracs.experiments.stats import analyse

        frames = [
            (label, read_results(path))
            for label, path in zip(_labels(results), results, strict=True)
        ]
        for path, (label, frame) in zip(results, frames, strict=True):
            if len(frame) == 0:
                raise fail(f"{path}: no trials (only a header)")
            analysis = analyse(frame)
            typer.echo(f"{label}: {analysis.n} trials")
            typer.echo(anova_text(analysis.anovas))
            for note in analysis.notes:
                typer.echo(note)
            typer.echo("")
        markdown = write_report(frames, out, test=cast(TwoSampleTest, test), figures=figures)
    except LeracsError as exc:
        raise fail(str(exc)) from None
    except OSError as exc:
        raise fail(f"cannot write the report to {out}: {exc}") from None
    typer.echo(f"report written to {markdown} and {markdown.with_suffix('.html')}")


def _is_persona_file(path: Path) -> bool:
    """A persona experiment's rows carry a persona_id column (thesis Table 4, Fig. 16)."""
    try:
        with path.open(encoding="utf-8") as handle:
            header = handle.readline()
    except OSError:
        return False
    return "persona_id" in header.split(",")


def register(parent: typer.Typer) -> None:
    """Add ``report`` to the ``leracs`` command."""
    parent.command("report")(report)

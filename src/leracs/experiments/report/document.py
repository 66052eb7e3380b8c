"""A small document model (headings, paragraphs, tables, figures) rendered to Markdown
and self-contained HTML, with the number formats every report uses."""

from __future__ import annotations

import base64
import html
import math
import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

from leracs.experiments.stats import metric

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
class Heading:
    level: int
    text: str

    def markdown(self, base: Path) -> str:
        return f"{'#' * self.level} {self.text}"

    def html(self) -> str:
        return f"<h{self.level}>{html.escape(self.text)}</h{self.level}>"


@dataclass(frozen=True)
class Paragraph:
    text: str

    def markdown(self, base: Path) -> str:
        return self.text

    def html(self) -> str:
        return f"<p>{html.escape(self.text)}</p>"


@dataclass(frozen=True)
class Table:
    header: Sequence[str]
    rows: Sequence[Sequence[str]]
    caption: str = ""
    numeric_from: int = 1  # columns from this index on are right-aligned

    def markdown(self, base: Path) -> str:
        return markdown_table(self)

    def html(self) -> str:
        return html_table(self)


@dataclass(frozen=True)
class FigureBlock:
    path: Path
    caption: str

    def markdown(self, base: Path) -> str:
        """The image linked relative to the report folder *base*, and its caption."""
        link = self.path.relative_to(base).as_posix()
        return f"![{self.caption}]({link})\n\n*{self.caption}*"

    def html(self) -> str:
        """The image embedded as base64 PNG, and its caption."""
        data = base64.b64encode(self.path.read_bytes()).decode("ascii")
        caption = html.escape(self.caption)
        return (
            f'<figure><img src="data:image/png;base64,{data}" alt="{caption}">'
            f"<figcaption>{caption}</figcaption></figure>"
        )


@dataclass
class Document:
    blocks: list[Heading | Paragraph | Table | FigureBlock] = field(default_factory=list)

    def heading(self, level: int, text: str) -> None:
        self.blocks.append(Heading(level, text))

    def paragraph(self, text: str) -> None:
        self.blocks.append(Paragraph(text))

    def table(self, table: Table) -> None:
        self.blocks.append(table)

    def figure(self, path: Path | None, caption: str) -> None:
        if path is not None:
            self.blocks.append(FigureBlock(path, caption))

    def markdown(self, base: Path) -> str:
        """Markdown with figure links relative to *base* (the report's folder)."""
        return "\n\n".join(block.markdown(base) for block in self.blocks) + "\n"

    def html(self, title: str) -> str:
        """One self-contained HTML page (figures embedded)."""
        body = "\n".join(block.html() for block in self.blocks)
        return _HTML_PAGE.format(title=html.escape(title), body=body)


def _md_cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def markdown_table(table: Table) -> str:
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


def html_table(table: Table) -> str:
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

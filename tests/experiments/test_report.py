"""The report: Markdown and self-contained HTML with tables, figures and a comparison."""

from __future__ import annotations

import re
from collections.abc import Callable
from pathlib import Path

import pandas as pd
import pytest
from PIL import Image

from leracs.experiments.report import anova_text, fmt_ci, fmt_p, write_report
from leracs.experiments.results import TrialResult, read_results, write_results
from leracs.experiments.stats import StatsError, analyse

RowsFactory = Callable[..., list[TrialResult]]


@pytest.fixture(scope="module")
def thesis_report(thesis_csv: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("report")
    return write_report([("thesis", read_results(thesis_csv))], out, dpi=60)


def test_thesis_report_holds_table_9_and_table_10(thesis_report: Path) -> None:
    text = thesis_report.read_text()
    assert thesis_report.name == "report.md"
    for row in (
        "| Task/Sequence Execution Success | C(Setting) | 1 | 0.01 | 0.148 | 0.702 | no |",
        "| Environment Interpretation Success | C(Task type) | 4 | 1.07 | 15.329 | < 0.001 | yes |",
        "| Task/Sequence Generation Success | C(Setting × Task type) | 4 | 0.36 | 16.000 |",
        "| Labeling Success (F1 Score) | C(Setting) | 1 | 0.29 | 24.637 | < 0.001 | yes |",
        "| 1 | 4 | -0.2750 | 0.0000 | -0.4058 | -0.1442 | yes |",
        "| complex | simple | 0.0650 | 0.0692 | -0.0052 | 0.1352 | no |",
        "| complex | simple | -0.1305 | 0.0000 | -0.1810 | -0.0800 | yes |",
        "| simple | 50 | 0.940 ± 0.068 | 0.920 ± 0.051 | 0.965 ± 0.025 |",
        "| Labeling Success (Precision) | 0.5810 | 0.7115 | -5.132 | 0.000002 | yes |",
    ):
        assert row in text
    assert text.count("C(Setting) |") == 6
    assert "## Comparison" not in text


def test_thesis_report_figures_are_pngs_embedded_in_the_html(thesis_report: Path) -> None:
    markdown = thesis_report.read_text()
    links = re.findall(r"!\[[^\]]*\]\((figures/[^)]+\.png)\)", markdown)
    assert len(links) == 7
    for link in links:
        with Image.open(thesis_report.parent / link) as image:
            assert image.format == "PNG" and image.width > 200 and image.height > 100
    page = (thesis_report.parent / "report.html").read_text()
    sources = re.findall(r'<img src="([^"]+)"', page)
    assert len(sources) == len(links)
    assert all(source.startswith("data:image/png;base64,") for source in sources)
    assert "http://" not in page and "https://" not in page
    assert '<td class="num">15.329</td>' in page


def test_report_of_a_tiny_synthetic_file(tmp_path: Path, synthetic_rows: list) -> None:
    path = write_results(synthetic_rows, tmp_path / "results.csv")
    out = write_report([("tiny", read_results(path))], tmp_path / "out", dpi=50)
    text = out.read_text()
    assert "24 trials; settings: simple, complex. Planners: symbolic." in text
    assert "| simple | (a.) | 6 |" in text and "| complex | 7 | (b.) | 3 |" in text
    assert "C(Setting × Task type)" in text
    assert len(list((tmp_path / "out" / "figures").glob("*.png"))) == 7


def test_single_setting_without_figures(tmp_path: Path, rows_factory: RowsFactory) -> None:
    frame = pd.DataFrame([row.model_dump() for row in rows_factory(settings=("simple",))])
    out = write_report([("simple only", frame)], tmp_path, figures=False)
    text = out.read_text()
    assert "Setting has a single level: left out of the ANOVA." in text
    assert "C(Task type)" in text and "C(Setting)" not in text
    assert "t-tests between settings" not in text
    assert not (tmp_path / "figures").exists()


def test_comparison_of_two_result_sets(
    tmp_path: Path, thesis_csv: Path, rows_factory: RowsFactory
) -> None:
    thesis = read_results(thesis_csv)
    ours = pd.DataFrame(
        [row.model_dump() for row in rows_factory(scenarios=(1, 2, 3, 4, 5), tse_shift=1.0)]
    )
    out = write_report([("thesis", thesis), ("ours", ours)], tmp_path, dpi=50)
    text = out.read_text()
    assert "## Comparison" in text
    assert "p from Welch's t-test (two-sided, unequal variances)" in text
    assert "| Metric | Setting | thesis (A) | ours (B) | B − A | p | Significant |" in text
    assert "| TSE | all | 0.930 ± 0.051 | 1.000 ± 0.000 | +0.070 | 0.008 | yes |" in text
    assert (tmp_path / "figures" / "comparison.png").is_file()
    assert "figures/2-ours-setting.png" in text

    mann = write_report(
        [("thesis", thesis), ("ours", ours)], tmp_path / "mw", test="mannwhitney", figures=False
    )
    assert "p from Mann-Whitney U test (two-sided)" in mann.read_text()


def test_empty_inputs_are_errors(tmp_path: Path, thesis_csv: Path) -> None:
    with pytest.raises(StatsError, match="no result sets"):
        write_report([], tmp_path)
    empty = read_results(thesis_csv).iloc[0:0]
    with pytest.raises(StatsError, match="'none' has no trials"):
        write_report([("none", empty)], tmp_path)


def test_text_formats(thesis_csv: Path) -> None:
    assert fmt_p(0.00021) == "< 0.001" and fmt_p(0.0157) == "0.016" and fmt_p(float("nan")) == "n/a"
    assert fmt_ci(0.94, 0.0682) == "0.940 ± 0.068" and fmt_ci(0.5, float("nan")) == "0.500"
    text = anova_text(analyse(read_results(thesis_csv)).anovas)
    lines = text.splitlines()
    assert lines[0] == "ANOVA (type II), residual df 90, n = 100"
    assert len(lines) == 3 + 18
    assert re.search(
        r"Environment Interpretation Success\s+C\(Setting\)\s+1\s+0\.11\s+6\.060\s+0\.016", text
    )

"""``leracs report``: prints the ANOVA, writes the report, fails in one line."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from typer.testing import CliRunner

from leracs.cli.report import app
from leracs.experiments.results import write_results

TERMS = ("C(Setting)", "C(Task type)", "C(Setting × Task type)")
#: Thesis Table 9, F and p to 3 decimals (p = 0.0002 prints as < 0.001).
TABLE_9_PRINTED = {
    "Task/Sequence Execution Success": [("0.148", "0.702"), ("0.221", "0.926"), ("1.254", "0.294")],
    "Environment Interpretation Success": [
        ("6.060", "0.016"),
        ("15.329", "< 0.001"),
        ("6.149", "< 0.001"),
    ],
    "Task/Sequence Generation Success": [
        ("5.444", "0.022"),
        ("28.444", "< 0.001"),
        ("16.000", "< 0.001"),
    ],
    "Labeling Success (Precision)": [("26.365", "< 0.001"), ("1.595", "0.183"), ("0.434", "0.784")],
    "Labeling Success (Recall/Sensitivity)": [
        ("0.606", "0.439"),
        ("0.503", "0.733"),
        ("0.151", "0.962"),
    ],
    "Labeling Success (F1 Score)": [("24.637", "< 0.001"), ("1.168", "0.330"), ("0.461", "0.764")],
}


def test_report_of_the_thesis_data_prints_table_9(thesis_csv: Path, tmp_path: Path) -> None:
    result = CliRunner().invoke(app, [str(thesis_csv), "--out", str(tmp_path / "r")])
    assert result.exit_code == 0, result.output
    out = result.stdout
    assert "sc_experiment_data: 100 trials" in out
    lines = out.splitlines()
    body = lines[lines.index(next(line for line in lines if line.startswith("-----"))) + 1 :]
    printed = [re.split(r"\s{2,}", line.strip()) for line in body[:18]]
    assert [(cells[0], cells[1], cells[4], cells[5]) for cells in printed] == [
        (title, term, f_value, p_text)
        for title, values in TABLE_9_PRINTED.items()
        for term, (f_value, p_text) in zip(TERMS, values, strict=True)
    ]
    assert f"report written to {tmp_path / 'r' / 'report.md'}" in out
    assert (tmp_path / "r" / "report.html").is_file()
    assert len(list((tmp_path / "r" / "figures").glob("*.png"))) == 7


def test_two_files_give_a_comparison(
    thesis_csv: Path, tmp_path: Path, synthetic_rows: list
) -> None:
    ours = write_results(synthetic_rows, tmp_path / "ours.csv")
    result = CliRunner().invoke(
        app, [str(thesis_csv), str(ours), "--out", str(tmp_path / "r"), "--no-figures"]
    )
    assert result.exit_code == 0, result.output
    assert "ours: 24 trials" in result.stdout
    report = (tmp_path / "r" / "report.md").read_text()
    assert "**ours against sc_experiment_data**" in report


@pytest.mark.parametrize(
    ("make_args", "message"),
    [
        (lambda d: [str(d / "missing.csv")], "leracs: results file not found: "),
        (lambda d: [str(d / "bad.csv")], "bad.csv: missing columns trial, tse"),
        (lambda d: [str(d / "ok.csv"), str(d / "missing.csv")], "results file not found"),
        (lambda d: [str(d / "ok.csv"), "--test", "anova"], "unknown test 'anova'; known: welch"),
        (lambda d: [str(d / "header.csv")], "header.csv: no trials (only a header)"),
    ],
)
def test_bad_input_exits_2_with_one_line(
    tmp_path: Path, synthetic_rows: list, make_args: object, message: str
) -> None:
    (tmp_path / "bad.csv").write_text("setting,scenario\nsimple,1\n")
    write_results([], tmp_path / "header.csv")
    write_results(synthetic_rows, tmp_path / "ok.csv")
    args = make_args(tmp_path)  # type: ignore[operator]
    result = CliRunner().invoke(app, [*args, "--out", str(tmp_path / "r"), "--no-figures"])
    assert result.exit_code == 2
    assert result.stderr.count("\n") == 1 and message in result.stderr
    assert "Traceback" not in result.output
    assert not (tmp_path / "r").exists()


def test_leracs_main_report_missing_file_exits_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from leracs.cli import main

    assert main(["report", str(tmp_path / "missing.csv")]) == 2
    assert "results file not found" in capsys.readouterr().err

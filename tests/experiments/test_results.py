"""Result rows and their CSV: the thesis's quirky file, our own, resumable appends."""

from __future__ import annotations

from pathlib import Path

import pytest

from leracs.errors import LeracsError
from leracs.experiments.results import (
    RESULT_COLUMNS,
    ResultsError,
    TrialResult,
    append_result,
    normalise_column,
    parse_header,
    read_results,
    read_trials,
    write_results,
)


def test_thesis_csv_reads_with_its_unbalanced_header(thesis_csv: Path) -> None:
    frame = read_results(thesis_csv)
    assert list(frame.columns[: len(RESULT_COLUMNS)]) == list(RESULT_COLUMNS)
    assert len(frame) == 100
    assert frame["setting"].value_counts().to_dict() == {"simple": 50, "complex": 50}
    assert sorted(frame["task_type"].unique()) == [1, 2, 3, 4, 5]
    assert frame["tries"].dtype.kind == "i" and frame["tse"].dtype.kind == "f"
    # thesis Tables 2-3: scenarios 1-5 general, 6-10 scene-specific
    assert set(frame.loc[frame["scenario"] <= 5, "specificity"]) == {"general"}
    assert set(frame.loc[frame["scenario"] > 5, "specificity"]) == {"specific"}


def test_thesis_means_match_the_text(thesis_csv: Path) -> None:
    means = read_results(thesis_csv).groupby("setting").mean(numeric_only=True)
    expected = {  # Sec. 3.1: simple / complex
        "tse": (0.94, 0.92),
        "ei": (0.92, 0.855),
        "tsg": (0.965, 0.93),
        "precision": (0.5810, 0.7115),
        "recall": (0.9433, 0.9623),
        "f1": (0.7046, 0.8125),
        "tries": (1.46, 1.86),
    }
    for column, (simple, complex_) in expected.items():
        assert means.loc["simple", column] == pytest.approx(simple, abs=6e-5)
        assert means.loc["complex", column] == pytest.approx(complex_, abs=6e-5)


def test_thesis_tries_count_the_feedback_rounds_plus_one(thesis_csv: Path) -> None:
    frame = read_results(thesis_csv)
    rounds = 4 * (1 - frame["ei"]) + 4 * (1 - frame["tsg"])
    assert ((1 + rounds).round() == frame["tries"]).all()


def test_write_then_read_gives_the_same_rows(tmp_path: Path, synthetic_rows: list) -> None:
    path = write_results(synthetic_rows, tmp_path / "sub" / "results.csv")
    assert read_trials(path) == synthetic_rows
    header = path.read_text().splitlines()[0].split(",")
    assert header[: len(RESULT_COLUMNS)] == list(RESULT_COLUMNS)
    assert header[len(RESULT_COLUMNS) :] == ["planner", "seed"]
    frame = read_results(path)
    assert len(frame) == len(synthetic_rows)
    assert frame["seed"].tolist() == [row.seed for row in synthetic_rows]


def test_append_is_resumable_and_drops_a_row_cut_off_mid_write(
    tmp_path: Path, synthetic_rows: list
) -> None:
    path = tmp_path / "results.csv"
    for row in synthetic_rows[:3]:
        append_result(row, path)
    assert path.read_text().count("setting,scenario") == 1
    with path.open("a") as stream:  # an interrupted write: no newline
        stream.write("simple,1,9,1,0.7")
    assert read_trials(path) == synthetic_rows[:3]
    append_result(synthetic_rows[3], path)
    assert read_trials(path) == synthetic_rows[:4]
    assert "simple,1,9," not in path.read_text()


def test_a_bad_finished_last_line_is_an_error_not_dropped(
    tmp_path: Path, synthetic_rows: list
) -> None:
    path = write_results(synthetic_rows[:2], tmp_path / "results.csv")
    with path.open("a") as stream:
        stream.write("simple,1,9,1,0.7\n")
    with pytest.raises(ResultsError, match=r"line 4: "):
        read_trials(path)


def test_append_with_a_new_column_widens_the_header(tmp_path: Path, synthetic_rows: list) -> None:
    path = tmp_path / "results.csv"
    append_result(synthetic_rows[0], path)
    extended = TrialResult.model_validate(
        {**synthetic_rows[1].model_dump(), "persona": "saboteur", "layout_id": "7"}
    )
    append_result(extended, path)
    assert parse_header(path)[-2:] == ["persona", "layout_id"]
    rows = read_trials(path)
    assert rows[0] == synthetic_rows[0]
    assert rows[1].persona == "saboteur"
    assert rows[1].model_extra == {"layout_id": "7"}


def test_missing_columns_name_what_is_expected(tmp_path: Path) -> None:
    path = tmp_path / "partial.csv"
    path.write_text("setting,scenario,trial,tse\nsimple,1,1,1\n")
    with pytest.raises(ResultsError) as caught:
        read_results(path)
    message = str(caught.value)
    assert "\n" not in message
    assert "missing columns ei, tsg, exec_time_s" in message
    assert "expected columns: setting, scenario, trial, tse" in message
    assert isinstance(caught.value, LeracsError)


def test_a_value_out_of_range_names_line_and_column(tmp_path: Path, synthetic_rows: list) -> None:
    path = write_results(synthetic_rows[:2], tmp_path / "results.csv")
    text = path.read_text().splitlines()
    fields = text[2].split(",")
    fields[RESULT_COLUMNS.index("tse")] = "1.5"
    path.write_text("\n".join([*text[:2], ",".join(fields)]) + "\n")
    with pytest.raises(ResultsError, match=r"results.csv: line 3: tse: .*less than or equal to 1"):
        read_results(path)


def test_a_header_only_file_has_no_rows_but_typed_columns(tmp_path: Path) -> None:
    frame = read_results(write_results([], tmp_path / "results.csv"))
    assert frame.shape == (0, len(RESULT_COLUMNS) + 1)
    assert frame["task_type"].dtype.kind == "i" and frame["f1"].dtype.kind == "f"


def test_missing_and_empty_files(tmp_path: Path) -> None:
    with pytest.raises(ResultsError, match="results file not found"):
        read_results(tmp_path / "nope.csv")
    (tmp_path / "empty.csv").write_text("")
    with pytest.raises(ResultsError, match="empty file; expected columns"):
        read_results(tmp_path / "empty.csv")


def test_task_type_letters_and_whole_floats_are_accepted(synthetic_rows: list) -> None:
    base = synthetic_rows[0].model_dump()
    assert TrialResult.model_validate({**base, "task_type": "c"}).task_type == 3
    assert TrialResult.model_validate({**base, "task_type": "Type (d.)"}).task_type == 4
    assert TrialResult.model_validate({**base, "scenario": "3.0"}).scenario == 3
    assert TrialResult.model_validate({**base, "task_type": 5}).task_letter == "e"
    with pytest.raises(ValueError):
        TrialResult.model_validate({**base, "task_type": "f"})
    with pytest.raises(ValueError, match="snake_case"):
        TrialResult.model_validate({**base, "Bad Name": "x"})


@pytest.mark.parametrize(
    ("raw", "column"),
    [
        ("'Setting'", "setting"),
        ("'Environment_Interpretation_Success", "ei"),
        ("'Task/Sequence_Generation_Success'", "tsg"),
        ("'Execution_Time'", "exec_time_s"),
        ("'Labeling Succes_(Recall)'", "recall"),
        ("'Labeling_Succes_(F1 Score)'", "f1"),
        ("'Task_Level'", "task_type"),
        ("Layout ID", "layout_id"),
    ],
)
def test_header_names_normalise(raw: str, column: str) -> None:
    assert normalise_column(raw) == column

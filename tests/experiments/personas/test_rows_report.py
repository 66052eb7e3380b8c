"""Result rows (CSV, resumable) and the report: Table 4 numbers by hand, Fig. 16 drawn."""

from __future__ import annotations

from pathlib import Path

import pytest

from leracs.experiments.personas.report import (
    THESIS_TABLE4,
    persona_report_markdown,
    summarize_categories,
    summarize_personas,
    table4_rows,
    write_persona_report,
)
from leracs.experiments.personas.rows import (
    ROW_COLUMNS,
    PersonaRow,
    RowsError,
    append_row,
    done_keys,
    read_rows,
    write_rows,
)


def row(pid: str, category: str, scenario: int, env: int, task: int, **extra: object) -> PersonaRow:
    values: dict[str, object] = {
        "persona_id": pid, "persona_name": f"Name {pid}", "category": category, "persona_kind": "profile",
        "setting": "simple", "scenario": scenario, "env_conversion": env, "task_conversion": task,
        "usefulness_before": 1.0, "usefulness_after": 1.5, "satisfaction_before": 0.5, "satisfaction_after": 1.0,
        "planner": "symbolic",
    }
    values.update(extra)
    return PersonaRow.model_validate(values)


@pytest.fixture
def rows() -> list[PersonaRow]:
    return [
        row("0001", "saboteur", 1, 1, 1, errors=1, errors_feedback_breaks=1, tries=2),
        row("0001", "saboteur", 2, 1, 0, errors=2, errors_plan_misses_goal=1, errors_instruction_contradicts=1),
        row("0001", "saboteur", 3, 0, 0, errors=1, errors_env_approved_wrong=1, usefulness_after=0.5),
        row("0001", "saboteur", 4, 1, 1),
        row("0002", "child", 1, 1, 1),
        row("0002", "child", 2, 1, 1),
        row("0002", "child", 3, 0, 0, error="ChatError: no reply"),
    ]


def test_rows_round_trip_and_resume(tmp_path: Path, rows: list[PersonaRow]) -> None:
    path = tmp_path / "r.csv"
    write_rows(path, rows[:3])
    for r in rows[3:]:
        append_row(path, r)
    back = read_rows(path)
    assert back == rows
    assert path.read_text().splitlines()[0] == ",".join(ROW_COLUMNS)
    assert done_keys(back) == {(r.persona_id, r.setting, r.scenario) for r in rows if not r.error}
    with path.open("a") as handle:
        handle.write("0003,Name,child")  # cut off mid-write
    assert read_rows(path) == rows
    bad = tmp_path / "bad.csv"
    bad.write_text("a,b\n1,2\n")
    with pytest.raises(RowsError, match="not a persona result file"):
        read_rows(bad)


def test_table4_by_hand(rows: list[PersonaRow]) -> None:
    saboteur, child = summarize_personas(rows)
    assert saboteur.label == "(1) Name 0001" and saboteur.trials == 4
    assert saboteur.env.mean == pytest.approx(0.75) and saboteur.task.mean == pytest.approx(0.5)
    # t(0.975, 3) = 3.182; std of (1, 1, 0, 1) = 0.5 -> half width 3.182 * 0.5 / 2
    assert saboteur.env.half_width == pytest.approx(3.1824 * 0.5 / 2, rel=1e-3)
    assert saboteur.usefulness_after.mean == pytest.approx((1.5 * 3 + 0.5) / 4)
    assert saboteur.errors == 4
    assert saboteur.error_kinds == {
        "errors_plan_misses_goal": 1, "errors_feedback_breaks": 1,
        "errors_instruction_contradicts": 1, "errors_env_approved_wrong": 1,
    }
    assert saboteur.tries.mean == pytest.approx(1.25)
    assert child.trials == 2 and child.failed == 1 and child.task.mean == 1.0  # the failed trial is left out
    cells = table4_rows([saboteur])[0]
    assert cells[:5] == ["(1) Name 0001", "Saboteur", "4", "75.00% ± 0.80", "50.00% ± 0.92"]
    *types, overall = summarize_categories(rows)
    assert [t.key for t in types] == ["saboteur", "child"] and overall.trials == 6


def test_report_files(tmp_path: Path, rows: list[PersonaRow]) -> None:
    path = write_persona_report(rows, tmp_path / "report", dpi=40)
    text = path.read_text()
    assert "offline profile personas" in text and "1 trials failed" in text
    assert "Table 4" in text and "Malik Johnson" in text  # ours and the thesis's
    for figure in ("personas_fig16_conversion.png", "personas_acceptance_errors.png"):
        assert (tmp_path / "report" / "figures" / figure).stat().st_size > 1000
        assert f"(figures/{figure})" in text
    table = (tmp_path / "report" / "table4.csv").read_text().splitlines()
    assert table[0].startswith("key,label,category,trials,errors,env,env_ci")
    assert len(table) == 1 + 2 + 3
    assert len(THESIS_TABLE4) == 5
    chat = [r.model_copy(update={"persona_kind": "chat:openai:gpt-4o"}) for r in rows]
    assert "chat model openai:gpt-4o" in persona_report_markdown(chat)

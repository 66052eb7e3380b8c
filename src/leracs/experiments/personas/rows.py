"""Result rows of the persona experiment: one per persona and scenario, and their CSV file.

Columns (:data:`ROW_COLUMNS`): who (persona id, name, category, kind: ``profile`` or
``chat:<model>``), where (setting, scenario, task type, layout seed, planner,
interpreter), what was said (the first instruction, how many instructions, and the kind
of each turn on a plan: ``approve``, ``answer``, ``destination``, ..., ``restate``,
``other``; comma-separated, in order), how it went (environment and task conversion 0/1,
whether a plan was approved, the goal predicate's verdict, feedback rounds, tries, plan
tries), the errors by kind and in total, the van der Laan usefulness and satisfaction before and after with the nine
ratings (``+2 +1 -2 ...``, items 1-9), the session id in the store, the wall time, and
an ``error`` text when the trial itself failed (no conversion is counted for it).
:func:`append_row` syncs each row to disk, so an interrupted run keeps every finished
row; :func:`read_rows` reads them back.
"""

from __future__ import annotations

import csv
import io
import os
from collections.abc import Iterable
from pathlib import Path

from pydantic import BaseModel, ConfigDict, ValidationError, field_validator

from leracs.errors import LeracsError
from leracs.experiments.personas.acceptance import AcceptanceRatings
from leracs.experiments.personas.driver import TrialRecord


class RowsError(LeracsError):
    """A persona result file that cannot be read."""


class PersonaRow(BaseModel):
    """One persona in one scenario."""

    model_config = ConfigDict(frozen=True)

    persona_id: str
    persona_name: str
    category: str
    persona_kind: str
    setting: str
    scenario: int
    task_type: str = ""
    seed: int = 0
    planner: str = ""
    interpreter: str = ""
    instruction: str = ""
    instructions: int = 0
    feedback_kinds: str = ""
    env_conversion: int = 0
    task_conversion: int = 0
    plan_approved: int = 0
    verdict: str = ""
    env_rounds: int = 0
    task_rounds: int = 0
    tries: int = 1
    plan_tries: int = 1
    errors: int = 0
    errors_plan_misses_goal: int = 0
    errors_feedback_breaks: int = 0
    errors_instruction_contradicts: int = 0
    errors_env_approved_wrong: int = 0
    usefulness_before: float | None = None
    usefulness_after: float | None = None
    satisfaction_before: float | None = None
    satisfaction_after: float | None = None
    ratings_before: str = ""
    ratings_after: str = ""
    executed: int | None = None
    executed_goal: int | None = None
    session_id: str = ""
    duration_s: float = 0.0
    error: str = ""

    @field_validator("usefulness_before", "usefulness_after", "satisfaction_before", "satisfaction_after",
                     "executed", "executed_goal", mode="before")
    @classmethod
    def _blank_is_none(cls, value: object) -> object:
        return None if value == "" else value

    @field_validator("persona_id", mode="before")
    @classmethod
    def _id(cls, value: object) -> object:
        text = str(value).strip()
        return text.zfill(4) if text.isdigit() else text

    @property
    def kinds(self) -> list[str]:
        """The kind of each of the persona's turns on a plan, in order."""
        return [k for k in self.feedback_kinds.split(",") if k]

    @property
    def first_plan(self) -> bool:
        """The first plan shown was approved and reaches the goal (plan tries = 1)."""
        return self.plan_tries == 1 and bool(self.task_conversion)

    @property
    def failed(self) -> bool:
        """The trial itself failed (a chat error, an exception): it has no measurements."""
        return bool(self.error)


ROW_COLUMNS: tuple[str, ...] = tuple(PersonaRow.model_fields)


def ratings_text(ratings: AcceptanceRatings | None) -> str:
    """``+2 +1 -2 +1 +2 -2 +2 -2 +1`` (items 1-9), or "" when not rated."""
    return "" if ratings is None else " ".join(f"{ratings.ratings[n]:+d}" for n in sorted(ratings.ratings))


#: Columns taken by name from the trial record, and from the scenario brief it was given.
_FROM_RECORD = (
    *("persona_id", "persona_name", "category", "persona_kind"),
    *("tries", "plan_tries", "verdict", "session_id", "duration_s"),
)
_FROM_BRIEF = ("setting", "scenario", "seed")
#: The error columns and the ErrorCounts field each counts.
_ERROR_COLUMNS = {
    "errors_plan_misses_goal": "plan_misses_goal",
    "errors_feedback_breaks": "feedback_breaks",
    "errors_instruction_contradicts": "instruction_contradicts",
    "errors_env_approved_wrong": "environment_approved_wrong",
}


def _flag(value: bool | None) -> int | None:
    return None if value is None else int(value)


def _acceptance(record: TrialRecord) -> dict[str, float | str | None]:
    """The acceptance columns: usefulness, satisfaction and ratings, before and after."""
    out: dict[str, float | str | None] = {}
    for when, ratings in (("before", record.before), ("after", record.after)):
        out[f"usefulness_{when}"] = None if ratings is None else ratings.usefulness
        out[f"satisfaction_{when}"] = None if ratings is None else ratings.satisfaction
        out[f"ratings_{when}"] = ratings_text(ratings)
    return out


def row_from_record(record: TrialRecord, *, planner: str, interpreter: str) -> PersonaRow:
    """The row of one finished trial."""
    brief = record.brief
    return PersonaRow.model_validate(
        {name: getattr(record, name) for name in _FROM_RECORD}
        | {name: getattr(brief, name) for name in _FROM_BRIEF}
        | {column: getattr(record.errors, name) for column, name in _ERROR_COLUMNS.items()}
        | _acceptance(record)
        | {
            "task_type": brief.task_type or "",
            "planner": planner,
            "interpreter": interpreter,
            "instruction": record.instructions[0] if record.instructions else "",
            "instructions": len(record.instructions),
            "env_conversion": int(record.environment_ok),
            "task_conversion": int(record.task_ok),
            "plan_approved": int(record.plan_approved),
            "env_rounds": record.environment_rounds,
            "task_rounds": record.task_rounds,
            "feedback_kinds": ",".join(record.feedback_kinds),
            "errors": record.errors.total,
            "executed": _flag(record.executed),
            "executed_goal": _flag(record.executed_goal),
        }
    )


def _csv_line(row: PersonaRow) -> str:
    buffer = io.StringIO()
    data = row.model_dump()
    csv.writer(buffer, lineterminator="\n").writerow(["" if data[c] is None else data[c] for c in ROW_COLUMNS])
    return buffer.getvalue()


def _header() -> str:
    return ",".join(ROW_COLUMNS) + "\n"


def write_rows(path: Path, rows: Iterable[PersonaRow]) -> Path:
    """Write *rows* (replacing *path*) with a header line."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp")
    with tmp.open("w", encoding="utf-8", newline="") as handle:
        handle.write(_header())
        for row in rows:
            handle.write(_csv_line(row))
    tmp.replace(path)
    return path


def has_current_columns(path: Path) -> bool:
    """Whether *path*'s header is :data:`ROW_COLUMNS` (a file of an older version is not:
    rewrite it with :func:`write_rows` before appending)."""
    try:
        with Path(path).open(encoding="utf-8") as handle:
            return handle.readline() == _header()
    except OSError:
        return False


def append_row(path: Path, row: PersonaRow) -> None:
    """Add one row to *path* (creating it with a header) and sync it to disk."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    new = not path.exists() or path.stat().st_size == 0
    with path.open("a", encoding="utf-8", newline="") as handle:
        if new:
            handle.write(_header())
        handle.write(_csv_line(row))
        handle.flush()
        os.fsync(handle.fileno())


def read_rows(path: Path) -> list[PersonaRow]:
    """The rows of a persona result file (a row cut off mid-write is skipped)."""
    try:
        text = Path(path).read_text(encoding="utf-8")
    except OSError as exc:
        raise RowsError(f"cannot read persona results {path}: {exc.strerror}") from None
    reader = csv.DictReader(io.StringIO(text))
    if reader.fieldnames is None:
        return []
    missing = [c for c in ("persona_id", "category", "setting", "scenario") if c not in reader.fieldnames]
    if missing:
        raise RowsError(f"{path} is not a persona result file: no column {', '.join(missing)}")
    rows: list[PersonaRow] = []
    records = list(reader)
    for number, record in enumerate(records, start=2):
        if None in record.values() and number == len(records) + 1:
            continue  # the last row was cut off while being written
        try:
            rows.append(PersonaRow.model_validate({k: v for k, v in record.items() if k in ROW_COLUMNS}))
        except ValidationError as exc:
            first = exc.errors()[0]
            where = ".".join(str(p) for p in first.get("loc", ()))
            raise RowsError(f"{path}, line {number}: {where}: {first.get('msg')}") from None
    return rows


def feedback_kind_counts(rows: Iterable[PersonaRow]) -> dict[str, int]:
    """How often each kind of turn on a plan was given over the trials that ran (approve, answer, ...)."""
    counts: dict[str, int] = {}
    for row in rows:
        if not row.failed:
            for kind in row.kinds:
                counts[kind] = counts.get(kind, 0) + 1
    return dict(sorted(counts.items()))


def done_keys(rows: Iterable[PersonaRow]) -> set[tuple[str, str, int]]:
    """(persona id, setting, scenario) of the rows that finished without a trial error."""
    return {(r.persona_id, r.setting, r.scenario) for r in rows if not r.failed}

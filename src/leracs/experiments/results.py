"""Result rows of the system-validation experiment and their CSV file.

One row per trial, in the columns of the thesis's published CSV
(``shared/data/sc_experiment_data.csv``): setting, scenario, trial, TSE, EI, TSG,
execution time (s), tries, precision, recall, F1 and task level, followed by optional
columns our runner adds (planner, seed, ...). Our files use the normalised names of
:data:`RESULT_COLUMNS`; the reader also accepts the thesis's header (single-quoted names,
one quote missing) and any spelling that differs only in case, spaces and punctuation.

The writer is resumable: :func:`append_result` adds one finished row and syncs it to disk,
so an interrupted run loses no finished row, and a row cut off mid-write is dropped on
the next read or append.

In the thesis's data, ``tries = 1 + env_rounds + task_rounds`` where each metric with
feedback scores ``1 - 0.25 * rounds``, i.e. ``tries = 1 + 4 (1 - EI) + 4 (1 - TSG)``
holds on all 100 rows (so at most 9).
"""

from __future__ import annotations

import csv
import io
import os
import re
import tempfile
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from leracs.errors import LeracsError

if TYPE_CHECKING:
    import pandas as pd

#: Required columns, in file order (normalised names).
RESULT_COLUMNS: tuple[str, ...] = (
    "setting",
    "scenario",
    "trial",
    "tse",
    "ei",
    "tsg",
    "exec_time_s",
    "tries",
    "precision",
    "recall",
    "f1",
    "task_type",
)
#: Optional columns with a meaning of their own; any other column is kept as text.
OPTIONAL_COLUMNS: tuple[str, ...] = (
    "specificity",
    "planner",
    "seed",
    "persona",
    "instruction",
    "error",
    "condition",
    "view",
    "stage",
    "reason",
    "disturbance",
    "excluded",
    "recoveries",
)
#: Thesis task types (Table 1) by level: 1 = (a.) ... 5 = (e.).
TASK_TYPE_LETTERS: tuple[str, ...] = ("a", "b", "c", "d", "e")

#: Header spellings, reduced to lower-case letters and digits, and the column they mean.
_HEADER_ALIASES: dict[str, str] = {
    "setting": "setting",
    "scenario": "scenario",
    "scenarioid": "scenario",
    "trial": "trial",
    "trialnumber": "trial",
    "tse": "tse",
    "tasksequenceexecutionsuccess": "tse",
    "ei": "ei",
    "environmentinterpretationsuccess": "ei",
    "tsg": "tsg",
    "tasksequencegenerationsuccess": "tsg",
    "exectimes": "exec_time_s",
    "executiontime": "exec_time_s",
    "executiontimes": "exec_time_s",
    "tries": "tries",
    "numberoftries": "tries",
    "precision": "precision",
    "labelingsuccessprecision": "precision",
    "labelingsuccesprecision": "precision",
    "recall": "recall",
    "labelingsuccessrecall": "recall",
    "labelingsuccesrecall": "recall",
    "f1": "f1",
    "f1score": "f1",
    "labelingsuccessf1score": "f1",
    "labelingsuccesf1score": "f1",
    "tasktype": "task_type",
    "tasklevel": "task_type",
}
_EXTRA_NAME = re.compile(r"^[a-z][a-z0-9_]*$")


class ResultsError(LeracsError):
    """A results file is missing, malformed or lacks columns."""


class TrialResult(BaseModel):
    """One trial of the validation experiment (one CSV row).

    Rates are per trial in [0, 1]: TSE is 0 or 1; EI and TSG are ``1 - 0.25 * rounds``
    of feedback when the trial ends successful, else 0. ``task_type`` is the thesis's
    level 1-5 for types (a.)-(e.); letters ``a``-``e`` are accepted on input. Extra
    fields (lower-case snake-case names) are allowed and kept as given.
    """

    model_config = ConfigDict(extra="allow", frozen=True)

    setting: str = Field(min_length=1, description="simple, complex, ... (lower case)")
    scenario: int = Field(ge=1, description="scenario id within the setting")
    trial: int = Field(ge=1, description="trial number within the scenario")
    tse: float = Field(ge=0.0, le=1.0, description="task/sequence execution success")
    ei: float = Field(ge=0.0, le=1.0, description="environment interpretation success")
    tsg: float = Field(ge=0.0, le=1.0, description="task/sequence generation success")
    exec_time_s: float = Field(ge=0.0, description="execution time of the trial (s)")
    tries: int = Field(ge=0, description="1 + feedback rounds (environment and task)")
    precision: float = Field(ge=0.0, le=1.0, description="labeling precision")
    recall: float = Field(ge=0.0, le=1.0, description="labeling recall")
    f1: float = Field(ge=0.0, le=1.0, description="labeling F1 score")
    task_type: int = Field(ge=1, le=5, description="thesis task level, 1-5 = (a.)-(e.)")
    specificity: Literal["general", "specific"] | None = None
    planner: str | None = None
    seed: int | None = None
    persona: str | None = None
    instruction: str | None = None
    error: str | None = None
    condition: str | None = Field(default=None, description="the trial's condition (clean, sensor, a+b, ...)")
    view: str | None = Field(default=None, description="wrist, fused or top")
    stage: Literal["", "perception", "plan", "execution", "crash"] | None = Field(
        default=None, description="where a failed trial failed (crash: its worker died twice); empty if it succeeded"
    )
    reason: str | None = Field(default=None, description="why it failed, in words")
    disturbance: str | None = Field(default=None, description="moved, slip or taken (disturbance condition)")
    excluded: bool | None = Field(default=None, description="not in TSE (see the validation trial)")
    recoveries: int | None = Field(default=None, ge=0, description="recoveries during the execution")

    @field_validator("setting")
    @classmethod
    def _lower_setting(cls, value: str) -> str:
        return value.strip().lower()

    @field_validator("task_type", mode="before")
    @classmethod
    def _task_letter(cls, value: object) -> object:
        if isinstance(value, str):
            text = value.strip().lower().removeprefix("type").strip(" ().")
            if text in TASK_TYPE_LETTERS:
                return TASK_TYPE_LETTERS.index(text) + 1
            return text
        return value

    @field_validator("scenario", "trial", "tries", "seed", "recoveries", mode="before")
    @classmethod
    def _integral_float(cls, value: object) -> object:
        # CSV writers (pandas among them) print whole numbers as "3.0".
        if isinstance(value, str) and re.fullmatch(r"\s*-?\d+\.0*\s*", value):
            return value.strip().split(".")[0]
        return value

    @model_validator(mode="after")
    def _extra_names(self) -> TrialResult:
        for name in self.model_extra or {}:
            if not _EXTRA_NAME.match(name):
                raise ValueError(f"extra column name {name!r} is not allowed; use lower-case snake_case")
        return self

    @property
    def task_letter(self) -> str:
        """The thesis's letter for the task type: a-e."""
        return TASK_TYPE_LETTERS[self.task_type - 1]

    def csv_values(self) -> dict[str, str]:
        """The row as CSV text by column name; unset optional fields are left out."""
        values: dict[str, str] = {}
        for name, value in self.model_dump().items():
            if value is None:
                continue
            values[name] = repr(value) if isinstance(value, float) else str(value)
        return values


def normalise_column(name: str) -> str:
    """The canonical column for a header name: thesis spellings map to RESULT_COLUMNS."""
    stripped = name.strip().strip("'\"").strip()
    key = re.sub(r"[^a-z0-9]", "", stripped.lower())
    if key in _HEADER_ALIASES:
        return _HEADER_ALIASES[key]
    return re.sub(r"[^a-z0-9]+", "_", stripped.lower()).strip("_")


def _describe_expected() -> str:
    return "expected columns: " + ", ".join(RESULT_COLUMNS) + " (thesis header names accepted)"


def _one_line(error: ValidationError) -> str:
    first = error.errors()[0]
    where = ".".join(str(part) for part in first["loc"]) or "row"
    return f"{where}: {first['msg']}"


def _read_text(path: Path) -> str:
    if not path.is_file():
        raise ResultsError(f"results file not found: {path}")
    try:
        return path.read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError) as exc:
        raise ResultsError(f"cannot read results file {path}: {exc}") from exc


def _parse(path: Path) -> tuple[list[str], list[TrialResult]]:
    """Header (normalised) and validated rows of a results file."""
    text = _read_text(path)
    reader = csv.reader(io.StringIO(text))
    records = [(reader.line_num, row) for row in reader if any(cell.strip() for cell in row)]
    if not records:
        raise ResultsError(f"{path}: empty file; {_describe_expected()}")
    header = [normalise_column(name) for name in records[0][1]]
    missing = [name for name in RESULT_COLUMNS if name not in header]
    if missing:
        raise ResultsError(f"{path}: missing columns {', '.join(missing)}; {_describe_expected()}")
    if len(set(header)) != len(header):
        duplicated = sorted({name for name in header if header.count(name) > 1})
        raise ResultsError(f"{path}: duplicated columns {', '.join(duplicated)}")
    unterminated = not text.endswith(("\n", "\r"))
    rows: list[TrialResult] = []
    for index, (number, record) in enumerate(records[1:], start=2):
        problem = ""
        if len(record) > len(header):
            problem = f"{len(record)} fields, the header has {len(header)}"
        else:
            fields = {name: value for name, value in zip(header, record, strict=False) if value != ""}
            try:
                rows.append(TrialResult.model_validate(fields))
            except ValidationError as exc:
                problem = _one_line(exc)
        if problem:
            if index == len(records) and unterminated:
                break  # a row cut off mid-write by an interrupted run: it never finished
            raise ResultsError(f"{path}: line {number}: {problem}")
    return header, rows


def read_trials(path: Path | str) -> list[TrialResult]:
    """All rows of a results file (ours or the thesis's), validated.

    Raises ResultsError (one line) for a missing file, missing columns or a bad value.
    """
    return _parse(Path(path))[1]


def read_results(path: Path | str) -> pd.DataFrame:
    """A results file as a DataFrame with normalised column names.

    Columns: :data:`RESULT_COLUMNS` (ints for scenario, trial, tries, task_type; floats
    for the rates and exec_time_s), then ``specificity`` (from the file, else the
    thesis's rule: scenarios 1-5 general, 6-10 scene-specific), then the other
    columns the file has. Shape: (trials, columns).
    """
    import pandas as pd

    header, rows = _parse(Path(path))
    columns = [*RESULT_COLUMNS, "specificity"]
    columns += [name for name in header if name not in columns]
    frame = pd.DataFrame([row.model_dump() for row in rows], columns=columns)
    if not rows:
        integers = ("scenario", "trial", "tries", "task_type")
        frame = frame.astype({name: "int64" if name in integers else "float64" for name in RESULT_COLUMNS[1:]})
    if "specificity" not in header:
        frame["specificity"] = [
            ("general" if row.scenario <= 5 else "specific") if row.scenario <= 10 else None for row in rows
        ]
    return frame


def _columns_for(rows: Sequence[TrialResult]) -> list[str]:
    columns = list(RESULT_COLUMNS)
    for row in rows:
        for name in row.csv_values():
            if name not in columns:
                columns.append(name)
    return columns


def _format_lines(columns: Sequence[str], rows: Iterable[TrialResult]) -> str:
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    for row in rows:
        values = row.csv_values()
        writer.writerow([values.get(name, "") for name in columns])
    return buffer.getvalue()


def write_results(rows: Iterable[TrialResult], path: Path | str) -> Path:
    """Write rows to a new CSV (replacing any file there, atomically); returns the path."""
    target = Path(path)
    row_list = list(rows)
    columns = _columns_for(row_list)
    text = ",".join(columns) + "\n" + _format_lines(columns, row_list)
    target.parent.mkdir(parents=True, exist_ok=True)
    handle, temp_name = tempfile.mkstemp(prefix=target.name, suffix=".tmp", dir=target.parent)
    try:
        with os.fdopen(handle, "w", encoding="utf-8", newline="") as stream:
            stream.write(text)
            stream.flush()
            os.fsync(stream.fileno())
        os.replace(temp_name, target)
    finally:
        Path(temp_name).unlink(missing_ok=True)  # already gone after a successful replace
    return target


def _drop_unfinished_line(path: Path) -> None:
    """Cut a last line that has no newline (a row interrupted mid-write)."""
    data = path.read_bytes()
    if data and not data.endswith((b"\n", b"\r")):
        cut = max(data.rfind(b"\n"), data.rfind(b"\r")) + 1
        with path.open("r+b") as stream:
            stream.truncate(cut)


def append_result(row: TrialResult, path: Path | str) -> Path:
    """Append one finished row, creating the file with a header if needed; returns the path.

    The row is flushed and synced before returning. When the row has a column the file's
    header lacks, the file is rewritten (atomically) with the wider header.
    """
    target = Path(path)
    if not target.is_file() or target.stat().st_size == 0:
        return write_results([row], target)
    _drop_unfinished_line(target)
    header, existing = _parse(target)
    if any(name not in header for name in row.csv_values()):
        return write_results([*existing, row], target)
    with target.open("a", encoding="utf-8", newline="") as stream:
        stream.write(_format_lines(header, [row]))
        stream.flush()
        os.fsync(stream.fileno())
    return target


def parse_header(path: Path | str) -> list[str]:
    """The normalised column names of a results file's header."""
    return _parse(Path(path))[0]

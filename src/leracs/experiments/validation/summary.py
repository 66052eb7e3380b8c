"""Figures of a validation run per condition: the means the bench prints and the README shows.

TSE leaves out the ``excluded`` trials (a goal out of the primitives' reach, met at the
start, or naming an object taken away); they are counted apart, and ``tse_all`` counts
each of them as a failure. EI, TSG, tries and F1 are over every
trial. Wall time is the sum of the trials' own wall-clock times (s).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from leracs.experiments.results import TrialResult

#: Failure stages a row may record (empty: the trial succeeded).
STAGES = ("perception", "plan", "execution", "crash")


def condition_of(row: TrialResult) -> str:
    return str(getattr(row, "condition", None) or "clean")


def _excluded(row: TrialResult) -> bool:
    value = getattr(row, "excluded", False)
    return value is True or str(value).lower() == "true"


@dataclass(frozen=True)
class ConditionSummary:
    """Means of one condition (rates in [0, 1])."""

    condition: str
    trials: int
    counted: int
    tse: float
    #: TSE over every trial, each excluded one counted as a failure
    tse_all: float
    ei: float
    tsg: float
    tries: float
    #: plans shown until the approved one (1 + task feedback rounds), over every trial
    plan_tries: float
    #: share of trials whose first plan was approved (plan tries = 1)
    first_plan: float
    f1: float
    wall_s: float
    stages: dict[str, int]
    recoveries: int


def summarise(rows: Sequence[TrialResult], condition: str) -> ConditionSummary:
    group = [r for r in rows if condition_of(r) == condition]
    counted = [r for r in group if not _excluded(r)]
    n = max(len(group), 1)
    stages = {s: sum(1 for r in group if getattr(r, "stage", "") == s) for s in STAGES}
    return ConditionSummary(
        condition=condition,
        trials=len(group),
        counted=len(counted),
        tse=sum(r.tse for r in counted) / max(len(counted), 1),
        tse_all=sum(r.tse for r in counted) / n,
        ei=sum(r.ei for r in group) / n,
        tsg=sum(r.tsg for r in group) / n,
        tries=sum(r.tries for r in group) / n,
        plan_tries=sum(_plan_tries(r) for r in group) / n,
        first_plan=sum(1 for r in group if _first_plan(r)) / n,
        f1=sum(r.f1 for r in group) / n,
        wall_s=sum(float(getattr(r, "wall_time_s", 0.0) or 0.0) for r in group),
        stages=stages,
        recoveries=sum(int(getattr(r, "recoveries", 0) or 0) for r in group),
    )


def _plan_tries(row: TrialResult) -> int:
    """Plans shown in the trial (1 + task rounds where the row predates the column)."""
    value = getattr(row, "plan_tries", None)
    return int(value) if value not in (None, "") else 1 + int(getattr(row, "task_rounds", 0) or 0)


def _first_plan(row: TrialResult) -> bool:
    """The first plan shown was approved: no task feedback and a plan that scored."""
    return _plan_tries(row) == 1 and row.tsg > 0 and getattr(row, "stage", "") != "plan"


def feedback_kind_counts(rows: Sequence[TrialResult], condition: str) -> dict[str, int]:
    """How often each kind of plan feedback was given in *condition* (approve, answer, ...)."""
    counts: dict[str, int] = {}
    for row in rows:
        if condition_of(row) != condition:
            continue
        for kind in str(getattr(row, "feedback_kinds", "") or "").split(","):
            if kind:
                counts[kind] = counts.get(kind, 0) + 1
    return dict(sorted(counts.items()))


def conditions_in(rows: Sequence[TrialResult], order: Sequence[str] = ()) -> list[str]:
    names = list(dict.fromkeys(order))
    return names + sorted({condition_of(r) for r in rows} - set(names))


def name_value_lines(rows: Sequence[TrialResult], order: Sequence[str] = ()) -> list[str]:
    """``tse_clean: 0.980`` lines per condition (the bench's output)."""
    lines = []
    for name in conditions_in(rows, order):
        s = summarise(rows, name)
        key = name.replace("+", "_")
        lines += [
            f"tse_{key}: {s.tse:.3f}",
            f"tse_all_{key}: {s.tse_all:.3f}",
            f"ei_{key}: {s.ei:.3f}",
            f"tsg_{key}: {s.tsg:.3f}",
            f"tries_{key}: {s.tries:.2f}",
            f"plan_tries_{key}: {s.plan_tries:.2f}",
            f"first_plan_{key}: {s.first_plan:.3f}",
            f"f1_{key}: {s.f1:.3f}",
            f"wall_time_s_{key}: {s.wall_s:.1f}",
        ]
    return lines


_HEADER = [
    "condition",
    "trials",
    "TSE",
    "TSE (excluded as failed)",
    "EI",
    "TSG",
    "tries",
    "plan tries",
    "first plan",
    "F1",
    "wall s",
    "failed at (perc/plan/exec/crash)",
    "excluded",
]


def condition_rows(rows: Sequence[TrialResult], order: Sequence[str] = ()) -> list[list[str]]:
    """The table of :func:`conditions_table` as cells (header first)."""
    out = [list(_HEADER)]
    for name in conditions_in(rows, order):
        s = summarise(rows, name)
        stages = "/".join(str(s.stages[k]) for k in STAGES)
        out.append(
            [
                name,
                str(s.trials),
                f"{100 * s.tse:.1f}%",
                f"{100 * s.tse_all:.1f}%",
                f"{100 * s.ei:.1f}%",
                f"{100 * s.tsg:.1f}%",
                f"{s.tries:.2f}",
                f"{s.plan_tries:.2f}",
                f"{100 * s.first_plan:.1f}%",
                f"{s.f1:.3f}",
                f"{s.wall_s:.0f}",
                stages,
                str(s.trials - s.counted),
            ]
        )
    return out


def conditions_table(rows: Sequence[TrialResult], order: Sequence[str] = ()) -> str:
    """A plain-text table, one line per condition."""
    return plain_table(condition_rows(rows, order))


_TABLE_METRICS = (
    ("TSE", "tse", True),
    ("EI", "ei", True),
    ("TSG", "tsg", True),
    ("tries", "tries", False),
    ("precision", "precision", False),
    ("recall", "recall", False),
    ("F1", "f1", False),
)


def metrics_table(rows: Sequence[TrialResult], settings: Sequence[str] | None = None) -> str:
    """Means per condition and setting: TSE, EI, TSG (in %), tries, precision, recall, F1, exec time (s)."""
    order = list(settings or [])
    order += sorted({r.setting for r in rows} - set(order))
    header = ["condition", "setting", "trials", *[name for name, _, _ in _TABLE_METRICS], "exec s"]
    lines = [header]
    for condition in conditions_in(rows):
        for setting in order:
            group = [r for r in rows if r.setting == setting and condition_of(r) == condition]
            if not group:
                continue
            cells = [condition, setting, str(len(group))]
            for _, column, percent in _TABLE_METRICS:
                pool = [r for r in group if not _excluded(r)] if column == "tse" else group
                mean = sum(float(getattr(r, column)) for r in pool) / max(len(pool), 1)
                cells.append(f"{100 * mean:.1f}%" if percent else f"{mean:.2f}" if column == "tries" else f"{mean:.3f}")
            cells.append(f"{sum(r.exec_time_s for r in group) / len(group):.1f}")
            lines.append(cells)
    return plain_table(lines)


def plain_table(lines: list[list[str]]) -> str:
    widths = [max(len(line[i]) for line in lines) for i in range(len(lines[0]))]
    return "\n".join(
        "  ".join(
            cell.ljust(w) if i < 2 else cell.rjust(w) for i, (cell, w) in enumerate(zip(line, widths, strict=True))
        )
        for line in lines
    )

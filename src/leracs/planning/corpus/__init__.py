"""An instruction corpus with the expected goal of every line (package data).

Each line of ``dev.jsonl`` and ``test.jsonl`` is a :class:`CorpusLine`: an instruction
written for one of the settings (``simple``, ``complex``, ``fuse_rack``, default layout
seed 0 unless the line says otherwise), in one of many styles (plain, a child's talk, an
expert's marker ids, a newcomer's hedges, typos, no punctuation, several sentences, goal
descriptions without a verb, a saboteur's impossible parts, ...), and the
:class:`~leracs.planning.goal.Goal` it asks for, over the setting's marker ids.
A goal with a ``question`` and no literals means the planner must ask (an ambiguous
reference, an absent object, an impossible request) instead of acting.

The corpus was written by hand and split once, at random (``random.Random(13)``, 35%
test), before any tuning of the offline planner; tests read ``dev`` only, the language
benchmark (``bench/language.py``) reads ``test``. New lines are appended to either
split; a failing test line is never moved into dev. The lines on references by place, size
and order (ids ``P0001``-``P0072``, layout seeds 0-2) were written before the planner
read them and split once at random (``random.Random(29)``, 35% test).

``fresh.jsonl`` is a second held-out split, written later by a writer who had read
neither the planner's code nor the corpus (only the scenarios and the goal schema); its
lines that repeat a dev or test line word for word were removed (two short ones, "Sort the
cubes by colour." and "Red at the bottom, blue on top.", were later written into dev
independently and left fresh). Nobody tunes on it.

``fresh2.jsonl`` is a third held-out split of 320 lines by two more writers who had read
neither the planner nor the corpus, only the thesis's scenarios, what the robot can do and
the goal schema, each in their own styles (one short and sloppy, a child, a formal office
worker; the other long and thinking aloud, non-native English, key=value notation, end
states). It holds references by place, size and order, seen from behind the robot's base
(left is the robot's left). Lines repeating an earlier split word for word were dropped (10).
It was measured once before the language redesign, and is never tuned on.

dev also holds 200 lines by one more such writer (``IW4-001``-``IW4-200``; the scenarios,
what the robot can do and the goal schema only), measured once before the reader was tuned
on them (117/200 right), 200 more by another (``IW5-001``-``IW5-200``, checklists, notes
to a colleague, conditions, bracket asides, Spanish mixed in, dictation, texting; 101/200
right before the reader was tuned on them), and first turns of dev dialogues (``DF-*``).
"""

from __future__ import annotations

import json
from functools import cache
from importlib import resources
from typing import TypeVar

from pydantic import BaseModel, ConfigDict, Field

from leracs.errors import LeracsError, UsageError
from leracs.planning.goal import Goal

SPLITS = ("dev", "test", "fresh", "fresh2")

_Line = TypeVar("_Line", bound=BaseModel)


class CorpusError(LeracsError):
    """A corpus file cannot be read."""


class CorpusLine(BaseModel):
    """One instruction and the goal it asks for."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    id: str
    setting: str = Field(description="simple, complex or fuse_rack")
    style: str = Field(description="how the line is written (plain, child, expert, typo, ...)")
    instruction: str
    goal: Goal = Field(description="the expected goal; a question and no literals: the planner must ask")
    seed: int = Field(default=0, ge=0, description="layout seed of the setting")

    @property
    def expects_question(self) -> bool:
        return not self.goal.literals and bool(self.goal.question)


@cache
def _load(split: str) -> tuple[CorpusLine, ...]:
    try:
        text = resources.files("leracs.planning.corpus").joinpath(f"{split}.jsonl").read_text("utf-8")
    except OSError as exc:
        raise CorpusError(f"cannot read the {split} corpus: {exc}") from None
    return tuple(read_jsonl(text, CorpusLine, f"{split}.jsonl"))


def read_jsonl(text: str, model: type[_Line], where: str) -> list[_Line]:
    """The *model* lines of JSONL *text* (blank lines skipped); a :class:`CorpusError` names
    the bad line of *where*."""
    out = []
    for number, line in enumerate(text.splitlines(), 1):
        if not line.strip():
            continue
        try:
            out.append(model.model_validate(json.loads(line)))
        except ValueError as exc:
            raise CorpusError(f"{where} line {number}: {exc}") from None
    return out


def load_corpus(split: str) -> list[CorpusLine]:
    """The lines of *split* (one of :data:`SPLITS`), in file order."""
    if split not in SPLITS:
        raise UsageError(f"unknown corpus split {split!r}; choose one of: {', '.join(SPLITS)}")
    return list(_load(split))


__all__ = ["SPLITS", "CorpusError", "CorpusLine", "load_corpus", "read_jsonl"]

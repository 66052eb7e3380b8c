"""A dialogue corpus: short conversations and the goal each one must end with (package data).

Each line of ``dialogues_<split>.jsonl`` is a :class:`DialogueLine`: 2-4 user turns in one
setting (``simple``, ``complex``, ``fuse_rack``; layout seed 0), in one style of the
instruction corpus, of one kind (answer, correction, addition, removal, reorder,
constraint, confirmation, approval, new, follow_up, unreadable). The first turn is an instruction;
each later turn answers the robot's question, corrects or confirms the plan shown,
approves it in words ("looks good"), or, after an approval, asks for the next task. An
empty turn is the user pressing Enter.

``goal`` is the goal of the plan under discussion after the last turn; for a follow-up,
the goal of the follow-up task on the table after the approved plan ran. A goal with a
``question`` and no literals means the robot must ask or explain instead of acting.

``dev`` and ``test`` were drawn from hand-written patterns (``bench/data/make_dialogues.py``,
seed 2027) and split by pattern family (``family``: one template of feedback or answer
wording; each group's templates split in half, seed 27), so no test line uses a wording
template of dev; tuning reads ``dev`` only. ``fresh`` comes from two writers who had read neither
the planner nor these splits, only the scenarios and what the robot can do; nobody tunes
on it. ``fresh2`` (110 lines) comes from one more such writer, who was also told only the
line format and the three tables; it was measured once before the reader's next change and
is never tuned on either. The dev lines ``DW4-001``-``DW4-130`` come from one more such writer
(told the scenarios, what the robot can do and the line format); they were measured once
before the reader was tuned on them (69/130 right) and are dev from then on.
"""

from __future__ import annotations

from functools import cache
from importlib import resources

from pydantic import BaseModel, ConfigDict, Field

from leracs.errors import UsageError
from leracs.planning.corpus import read_jsonl
from leracs.planning.goal import Goal

DIALOGUE_SPLITS = ("dev", "test", "fresh", "fresh2")
KINDS = (
    "answer", "correction", "addition", "removal", "reorder", "constraint", "confirmation",
    "approval", "new", "follow_up", "unreadable",
)  # fmt: skip


class DialogueLine(BaseModel):
    """One short conversation and the goal it must end with."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    id: str
    setting: str = Field(description="simple, complex or fuse_rack")
    style: str = Field(description="how the turns are written (a style of the instruction corpus)")
    kind: str = Field(description="what the later turns do: " + ", ".join(KINDS))
    family: str = Field(default="", description="the pattern family (template) the line was drawn from")
    turns: list[str] = Field(min_length=2, max_length=4, description="the user's turns; '' presses Enter")
    goal: Goal = Field(description="the goal after the last turn; a question and no literals: the robot asks")
    keep: bool = Field(default=False, description="the writer insists on the line as written")

    @property
    def expects_question(self) -> bool:
        return not self.goal.literals


def read_dialogues(text: str, where: str) -> list[DialogueLine]:
    """The dialogue lines of JSONL *text*; a :class:`CorpusError` names the bad line."""
    return read_jsonl(text, DialogueLine, where)


@cache
def _load(split: str) -> tuple[DialogueLine, ...]:
    name = f"dialogues_{split}.jsonl"
    folder = resources.files("leracs.planning.corpus")
    if not folder.joinpath(name).is_file():
        return ()
    return tuple(read_dialogues(folder.joinpath(name).read_text("utf-8"), name))


def load_dialogues(split: str) -> list[DialogueLine]:
    """The dialogues of *split* (``dev``, ``test``, ``fresh`` or ``fresh2``; empty when not written yet)."""
    if split not in DIALOGUE_SPLITS:
        raise UsageError(f"unknown dialogue split {split!r}; choose one of: {', '.join(DIALOGUE_SPLITS)}")
    return list(_load(split))

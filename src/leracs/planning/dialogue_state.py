"""The state of a conversation about a plan, and how a planner reads one user turn against it.

Dialogue state tracking, kept small: the robot's open question (the slot it waits for and
the options it offered), the objects the last turns talked about or the last execution
moved, and whether the plan shown was approved. The Goal under discussion is the one the
plan shown was made for (``TaskPlan.intent``), so it is not kept twice. A :class:`TurnReader` (the symbolic planner is
one) reads a turn in this order: an answer to the open question, an edit of the goal, a
confirmation, an approval in words, a follow-up about the focus, and only then a new
instruction; the :class:`Reading` says which, and gives the new Goal to plan.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum
from typing import Protocol, runtime_checkable

from pydantic import BaseModel, ConfigDict, Field

from leracs.planning.goal import Goal
from leracs.planning.plan import TaskPlan
from leracs.robot.markers import MarkerMap
from leracs.scene.environment import Environment

__all__ = ["Act", "DialogueState", "Goal", "Pending", "Reading", "TurnContext", "TurnReader"]


class Act(StrEnum):
    """What a user turn was read as."""

    INSTRUCTION = "instruction"  # a new task: plan ``Reading.instruction``
    ANSWER = "answer"  # fills the open question's slot: plan ``Reading.instruction``
    EDIT = "edit"  # changes the goal under discussion: plan ``Reading.goal``
    FOLLOW_UP = "follow_up"  # a next task about the focus ("now give it to me"): plan ``Reading.goal``
    CONFIRM = "confirm"  # the plan already does what was said: keep it
    APPROVE = "approve"  # approval in words ("looks good")
    ASK = "ask"  # nothing to plan: say ``Reading.reply`` (the question again, how to go on, what I can do)


class Pending(BaseModel):
    """The robot's open question: what it asked, the slot it waits for, the options offered."""

    model_config = ConfigDict(extra="forbid")

    question: str
    slot: str = Field(default="object", description="object, destination or task")
    phrase: str = Field(default="", description="the words of the instruction the question is about")
    options: list[str] = Field(default_factory=list, description="marker ids offered")
    instruction: str = Field(default="", description="the instruction the question is about")
    asked: int = Field(default=1, ge=1, description="how often it was asked (a repeat uses other words)")


class DialogueState(BaseModel):
    """What the conversation is about; stored with the session."""

    model_config = ConfigDict(extra="forbid")

    pending: Pending | None = None
    focus: list[str] = Field(default_factory=list, description="marker ids the last turns talked about")
    moved: list[str] = Field(default_factory=list, description="marker ids the last execution moved")
    approved: bool = False
    executed: bool = Field(default=False, description="the goal's plan ran; a turn now starts the next task")


class Reading(BaseModel):
    """One user turn, read against the state."""

    model_config = ConfigDict(extra="forbid")

    act: Act
    goal: Goal | None = None
    instruction: str = Field(default="", description="the text to plan (instruction and answer)")
    reply: str = Field(default="", description="one sentence: what changed, or what to say")
    pending: Pending | None = None
    focus: list[str] = Field(default_factory=list)


@dataclass(frozen=True)
class TurnContext:
    """What a user turn is read against: the table, its markers and the plan under discussion."""

    environment: Environment
    markers: MarkerMap | None = None
    plan: TaskPlan | None = None


@runtime_checkable
class TurnReader(Protocol):
    """A planner that reads a user turn against the dialogue state."""

    def read_turn(self, state: DialogueState, text: str, context: TurnContext) -> Reading: ...

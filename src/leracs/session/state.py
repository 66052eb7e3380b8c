"""What a chat session knows between two user actions, in one place.

:class:`SessionState` is the data the session's collaborators share (the state machine,
the reviewed environment and marker map, the plan under review and its check, counters,
the goal a recovery keeps); :class:`DialogueState` is what the conversation so far means
for the next turn (the goal, the question waiting for an answer, the objects talked
about, the last plan and whether it was approved, what the last execution moved).
:class:`InState` makes a field of the state an attribute of the session.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Generic, TypeVar, overload

from leracs.planning.dialogue_state import DialogueState as ReaderState
from leracs.planning.dialogue_state import Pending
from leracs.planning.goal import Goal
from leracs.planning.plan import TaskPlan
from leracs.robot.markers import MarkerMap
from leracs.scene.environment import Environment
from leracs.session.components import CheckReport
from leracs.session.events import Outcome
from leracs.session.machine import Machine
from leracs.session.recovery import RecoveryPolicy


class StoredDialogue(ReaderState):
    """The dialogue state as stored with the session, with the plan it is about."""

    plan_id: int | None = None


@dataclass
class DialogueState:
    """What the conversation so far means for the next turn.

    goal: the Goal of the last plan (None when its planner gave none); question: what the
    robot asked and the user has not answered yet; slot: the part of the goal that answer
    fills (an object, a place; empty while nothing says which); focus: marker ids of the
    objects the last plan is about, in order of mention; plan_id and approved: the last
    plan and whether the user approved it; moved: marker ids the last execution picked or
    pushed. The session keeps these up to date; reading them to understand the next turn
    is the conversation's work.
    """

    goal: Goal | None = None
    question: str = ""
    slot: str = ""
    focus: list[str] = field(default_factory=list)
    plan_id: int | None = None
    approved: bool = False
    moved: list[str] = field(default_factory=list)
    #: The open question as a turn reader asked it (slot, the words it is about, the options).
    pending: Pending | None = None

    def reader_state(self) -> ReaderState:
        """What a planner that reads turns gets (:class:`~leracs.planning.dialogue_state.TurnReader`)."""
        return ReaderState(pending=self.pending, focus=list(self.focus), moved=list(self.moved), approved=self.approved)

    def asked(self, pending: Pending | None) -> None:
        """The question the robot asked now (None: none is open)."""
        self.pending = pending
        self.question = "" if pending is None else pending.question
        self.slot = "" if pending is None else pending.slot

    def to_json(self) -> dict[str, Any]:
        """What is stored with the session (the goal is stored with the plan)."""
        stored = StoredDialogue(plan_id=self.plan_id, **self.reader_state().model_dump())
        return stored.model_dump(mode="json", exclude={"executed"})

    def load_json(self, data: dict[str, Any]) -> None:
        """The stored state, where it is about the plan under review (plan_id as stored)."""
        stored = StoredDialogue.model_validate(data)
        if stored.plan_id != self.plan_id:
            return
        self.focus = stored.focus or self.focus
        self.moved, self.approved = stored.moved, stored.approved
        self.asked(stored.pending)

    def planned(self, plan: TaskPlan, plan_id: int) -> None:
        """A new plan is under review."""
        self.goal = plan.goal
        self.question, self.slot, self.pending = plan.question.strip(), "", None
        self.focus = [] if plan.goal is None else plan.goal.marker_ids()
        self.plan_id, self.approved = plan_id, False

    def executed(self, moved: list[str]) -> None:
        """An execution ended; *moved* are the markers its steps picked or pushed."""
        self.moved = list(dict.fromkeys(moved))


@dataclass
class SessionState:
    """The data a chat session's collaborators share (one per session, under its lock)."""

    machine: Machine = field(default_factory=Machine)
    recovery: RecoveryPolicy = field(default_factory=RecoveryPolicy)
    environment: Environment | None = None
    markers: MarkerMap = field(default_factory=dict)
    environment_id: int | None = None
    instruction_text: str = ""
    plan: TaskPlan | None = None
    plan_id: int | None = None
    check_report: CheckReport | None = None
    snapshots: int = 0
    runs: int = 0
    outcome: Outcome | None = None
    #: Re-plans after mismatches since the user's instruction, and the goal they keep.
    recoveries: int = 0
    goal: Goal | None = None
    #: Where the goal's push targets stood when it was first planned (kept by re-plans).
    spots: dict[str, tuple[float, float]] = field(default_factory=dict)
    dialogue: DialogueState = field(default_factory=DialogueState)

    def approval_blocker(self) -> str:
        """Why the plan under review cannot be approved ('' when it can)."""
        plan, report = self.plan, self.check_report
        if plan is None or report is None:
            return "there is no plan to approve: answer the question or give a new instruction"
        if plan.asks_user and not plan.task_cohesion.task_sequence:
            return f"the planner asks: {plan.question} — answer it as feedback or give a new instruction"
        if not report.summary.ok:
            issues = "; ".join(report.summary.issues[:3])
            return f"the plan did not pass the check ({issues}); give feedback or a new instruction"
        return ""


T = TypeVar("T")


class InState(Generic[T]):
    """An attribute of the owner that is the field of the same name of its ``state``."""

    def __set_name__(self, owner: type, name: str) -> None:
        self.name = name

    @overload
    def __get__(self, obj: None, objtype: type | None = None) -> InState[T]: ...

    @overload
    def __get__(self, obj: Any, objtype: type | None = None) -> T: ...

    def __get__(self, obj: Any, objtype: type | None = None) -> T | InState[T]:
        if obj is None:
            return self
        value: T = getattr(obj.state, self.name)
        return value

    def __set__(self, obj: Any, value: T) -> None:
        setattr(obj.state, self.name, value)

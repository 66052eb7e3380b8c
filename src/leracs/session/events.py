"""Wire formats of a chat session: turns, step events, outcomes and session summaries.

These pydantic models are what the store writes, what the REST API returns and what the
WebSocket pushes; the terminal chat prints the same values. Times are Unix seconds (UTC),
durations seconds.
"""

from __future__ import annotations

from enum import StrEnum
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field


class Role(StrEnum):
    """Who speaks in a turn."""

    ROBOT = "robot"
    USER = "user"
    SYSTEM = "system"


class TurnKind(StrEnum):
    """What a turn carries; ``data`` holds the structured value for the non-text kinds."""

    TEXT = "text"
    ENVIRONMENT = "environment"  # data: {"environment": thesis dict, "source": ...}
    PLAN = "plan"  # data: {"plan_id": int, "plan": thesis dict, "check": CheckSummary}
    QUESTION = "question"  # the planner asks the user to rephrase
    IMAGE = "image"  # data: {"snapshot": int, "images": {kind: url path}}
    FEEDBACK = "feedback"  # the user's correction of an environment or a plan
    INSTRUCTION = "instruction"
    APPROVAL = "approval"
    OUTCOME = "outcome"  # data: Outcome
    ERROR = "error"


class Turn(BaseModel):
    """One line of the chat as the user saw it; ``seq`` counts from 1 within a session."""

    model_config = ConfigDict(frozen=True)

    seq: int = Field(ge=1)
    at: float = Field(description="Unix time, s")
    role: Role
    kind: TurnKind
    text: str
    data: dict[str, Any] = Field(default_factory=dict)


class StepEventModel(BaseModel):
    """Progress of one step of an execution run (index 0-based)."""

    model_config = ConfigDict(frozen=True)

    run: int = Field(ge=0, description="execution run number within the session, from 0")
    index: int = Field(ge=0)
    total: int = Field(ge=0)
    call: str
    status: Literal["running", "done", "failed", "cancelled"]
    duration_s: float = 0.0
    reason: str = ""
    message: str = ""
    at: float = 0.0


class CheckSummary(BaseModel):
    """What the plan checker found: issues block execution, differences are only shown."""

    model_config = ConfigDict(frozen=True)

    ok: bool
    issues: list[str] = Field(default_factory=list)
    differences: list[str] = Field(
        default_factory=list,
        description="where the planner's environment_after differs from the checker's prediction",
    )
    predicted: dict[str, Any] | None = Field(
        default=None, description="the checker's environment_after (thesis dict), which the session uses"
    )


class Outcome(BaseModel):
    """The result of executing a plan and looking again."""

    model_config = ConfigDict(frozen=True)

    run: int = Field(ge=0)
    completed: int = Field(ge=0)
    total: int = Field(ge=0)
    executed: bool = Field(description="every step ran")
    goal_reached: bool = Field(description="every step ran and the observed environment matches the prediction")
    failure: str = Field(default="", description="the failed step's reason and message, if any")
    differences: list[str] = Field(default_factory=list, description="predicted vs observed")
    duration_s: float = 0.0
    predicted: dict[str, Any] | None = None
    observed: dict[str, Any] | None = None
    recoveries: int = Field(default=0, ge=0, description="times the session looked again and planned again")
    recording: str | None = Field(default=None, description="video of the execution, relative to the session folder")

    def summary(self) -> str:
        """One line for the chat."""
        after = f" after {self.recoveries} recover{'ies' if self.recoveries != 1 else 'y'}" if self.recoveries else ""
        if self.goal_reached:
            return (
                f"Goal reached{after}: {self.completed}/{self.total} steps done in {self.duration_s:.1f} s; "
                "the observed environment matches the predicted one."
            )
        head = (
            f"Executed {self.completed}/{self.total} steps in {self.duration_s:.1f} s"
            if self.executed
            else f"Stopped after {self.completed}/{self.total} steps: {self.failure}"
        )
        if self.differences:
            return f"{head}; the observed environment differs: " + "; ".join(self.differences)
        return f"{head}; the observed environment matches the predicted one."


class ImageRef(BaseModel):
    """A stored image of a snapshot; ``path`` is relative to the session's folder."""

    model_config = ConfigDict(frozen=True)

    snapshot: int = Field(ge=0)
    kind: str = Field(description="rgb, annotated, overlay, depth")
    path: str
    camera: str = ""
    width: int = 0
    height: int = 0


class SessionSummary(BaseModel):
    """A session as the list of sessions shows it."""

    model_config = ConfigDict(frozen=True)

    id: str
    title: str
    created_at: float
    updated_at: float
    state: str
    planner: str
    turns: int = 0


class SessionDetail(BaseModel):
    """Everything needed to show or resume a session."""

    model_config = ConfigDict(frozen=True)

    summary: SessionSummary
    allowed: list[str] = Field(description="actions the session accepts now")
    turns: list[Turn]
    environment: dict[str, Any] | None = None
    plan: dict[str, Any] | None = None
    plan_id: int | None = None
    check: CheckSummary | None = None
    images: dict[str, str] = Field(default_factory=dict, description="kind -> URL of the latest snapshot")
    steps: list[StepEventModel] = Field(default_factory=list, description="events of the latest run")
    outcome: Outcome | None = None
    executing: bool = False


class Message(BaseModel):
    """What the WebSocket pushes: a turn, a step event, a state change or a new frame."""

    model_config = ConfigDict(frozen=True)

    type: Literal["turn", "step", "state", "frame", "hello"]
    session_id: str
    turn: Turn | None = None
    step: StepEventModel | None = None
    state: str | None = None
    allowed: list[str] | None = None
    images: dict[str, str] | None = None

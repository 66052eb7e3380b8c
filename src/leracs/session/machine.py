"""The chat loop as an explicit state machine (thesis Sec. 2.1, Fig. 3 and Fig. 17).

::

    new ──snapshot──▶ environment_review ──approve──▶ awaiting_instruction
                        │  ▲ feedback (≤ 4)               │ instruction
                        └──┘                              ▼
    awaiting_instruction ◀──observed── executing ◀──execute── plan_approved ◀──approve── plan_review
                                                                              feedback (≤ 4) ↺

A snapshot may be taken again from any state but ``executing`` (it restarts the review of
the environment); ``close`` ends the session. The machine holds no I/O: the session asks
it whether an action is allowed, does the work, then records the transition.
"""

from __future__ import annotations

from enum import StrEnum

from leracs.errors import LeracsError

#: The thesis allowed at most four feedback rounds on the environment and on the plan.
MAX_FEEDBACK_ROUNDS = 4


class SessionStateError(LeracsError):
    """An action the session does not accept in its present state."""


class State(StrEnum):
    NEW = "new"
    ENVIRONMENT_REVIEW = "environment_review"
    AWAITING_INSTRUCTION = "awaiting_instruction"
    PLAN_REVIEW = "plan_review"
    PLAN_APPROVED = "plan_approved"
    EXECUTING = "executing"
    CLOSED = "closed"


class Action(StrEnum):
    SNAPSHOT = "snapshot"
    FEEDBACK = "feedback"
    APPROVE = "approve"
    INSTRUCTION = "instruction"
    EXECUTE = "execute"
    OBSERVED = "observed"  # the execution ended and the table was looked at again
    CLOSE = "close"


_ANY_BUT_EXECUTING = (
    State.NEW,
    State.ENVIRONMENT_REVIEW,
    State.AWAITING_INSTRUCTION,
    State.PLAN_REVIEW,
    State.PLAN_APPROVED,
)

#: (state, action) -> next state. FEEDBACK keeps the state; the session counts rounds.
TRANSITIONS: dict[tuple[State, Action], State] = {
    **{(s, Action.SNAPSHOT): State.ENVIRONMENT_REVIEW for s in _ANY_BUT_EXECUTING},
    **{(s, Action.CLOSE): State.CLOSED for s in _ANY_BUT_EXECUTING},
    (State.ENVIRONMENT_REVIEW, Action.FEEDBACK): State.ENVIRONMENT_REVIEW,
    (State.ENVIRONMENT_REVIEW, Action.APPROVE): State.AWAITING_INSTRUCTION,
    (State.AWAITING_INSTRUCTION, Action.INSTRUCTION): State.PLAN_REVIEW,
    (State.PLAN_REVIEW, Action.INSTRUCTION): State.PLAN_REVIEW,
    (State.PLAN_REVIEW, Action.FEEDBACK): State.PLAN_REVIEW,
    (State.PLAN_REVIEW, Action.APPROVE): State.PLAN_APPROVED,
    (State.PLAN_APPROVED, Action.INSTRUCTION): State.PLAN_REVIEW,
    (State.PLAN_APPROVED, Action.EXECUTE): State.EXECUTING,
    (State.EXECUTING, Action.OBSERVED): State.AWAITING_INSTRUCTION,
}

_DOING = {
    State.NEW: "no snapshot has been taken yet",
    State.ENVIRONMENT_REVIEW: "the environment is waiting for feedback or approval",
    State.AWAITING_INSTRUCTION: "the robot is waiting for an instruction",
    State.PLAN_REVIEW: "the plan is waiting for feedback or approval",
    State.PLAN_APPROVED: "the plan is approved and waiting to be executed",
    State.EXECUTING: "the robot is executing a plan",
    State.CLOSED: "the session is closed",
}


class Machine:
    """The present state and the feedback rounds used in it."""

    def __init__(self, state: State = State.NEW, environment_rounds: int = 0, plan_rounds: int = 0) -> None:
        self.state = state
        self.environment_rounds = environment_rounds
        self.plan_rounds = plan_rounds

    def allowed(self) -> list[Action]:
        """Actions accepted now, in a stable order."""
        out = [a for a in Action if (self.state, a) in TRANSITIONS]
        if Action.FEEDBACK in out and self.rounds_left() == 0:
            out.remove(Action.FEEDBACK)
        return out

    def rounds_left(self) -> int:
        """Feedback rounds still allowed in the present review (0 outside a review)."""
        if self.state is State.ENVIRONMENT_REVIEW:
            return MAX_FEEDBACK_ROUNDS - self.environment_rounds
        if self.state is State.PLAN_REVIEW:
            return MAX_FEEDBACK_ROUNDS - self.plan_rounds
        return 0

    def check(self, action: Action) -> State:
        """The state *action* leads to; raises :class:`SessionStateError` if not allowed."""
        target = TRANSITIONS.get((self.state, action))
        if target is None:
            allowed = ", ".join(a.value for a in self.allowed()) or "nothing"
            raise SessionStateError(f"cannot {action.value} now: {_DOING[self.state]}; allowed: {allowed}")
        if action is Action.FEEDBACK and self.rounds_left() <= 0:
            what = "environment" if self.state is State.ENVIRONMENT_REVIEW else "plan"
            other = "approve or take a new snapshot" if what == "environment" else "approve or give a new instruction"
            raise SessionStateError(f"no feedback rounds left for this {what} (at most {MAX_FEEDBACK_ROUNDS}); {other}")
        return target

    def apply(self, action: Action) -> State:
        """Record *action*: move to its target state and count feedback rounds."""
        target = self.check(action)
        if action is Action.FEEDBACK:
            if self.state is State.ENVIRONMENT_REVIEW:
                self.environment_rounds += 1
            else:
                self.plan_rounds += 1
        elif action is Action.SNAPSHOT:
            self.environment_rounds = 0
        elif action is Action.INSTRUCTION:
            self.plan_rounds = 0
        self.state = target
        return target

"""The conversation's state in a session: read each turn through the planner, remember the
goal, the open question, the objects in focus and what the last execution moved; stored
with the session so that ``--resume`` and a restarted server go on where they were.

A planner that reads turns (:class:`~leracs.planning.dialogue_state.TurnReader`, the
symbolic planner) gets every user turn with this state; one that does not (an LLM planner
with its own conversation) gets the feedback as before, and the state only follows the
plans and executions.
"""

from __future__ import annotations

import logging

from leracs.planning.dialogue_state import Act, DialogueState, Reading, TurnReader
from leracs.planning.plan import TaskPlan
from leracs.planning.registry import Planner
from leracs.robot.markers import MarkerMap
from leracs.robot.primitives import REGISTRY
from leracs.scene.environment import Environment
from leracs.session.store import Store

log = logging.getLogger(__name__)

#: Primitives whose first argument is an object the robot moves (or opens).
_MOVING = ("pick", "push", "opendrawer")


class Dialogue:
    """The dialogue state of one session, written to the store after every change."""

    def __init__(self, store: Store, session_id: str, state: DialogueState | None = None) -> None:
        self.store = store
        self.session_id = session_id
        self.state = state or DialogueState()

    @classmethod
    def load(cls, store: Store, session_id: str) -> Dialogue:
        data = store.dialogue(session_id)
        try:
            state = DialogueState.model_validate(data) if data else None
        except ValueError as exc:  # a state written by another version: start afresh, keep the session
            log.warning("session %s: the stored dialogue state is not readable (%s); starting afresh", session_id, exc)
            state = None
        return cls(store, session_id, state)

    def save(self) -> None:
        self.store.save_dialogue(self.session_id, self.state.model_dump(mode="json"))

    # ---- reading a turn ----------------------------------------------------------------
    @staticmethod
    def reads(planner: Planner) -> bool:
        return isinstance(planner, TurnReader)

    def read(
        self, planner: Planner, text: str, environment: Environment, markers: MarkerMap, plan: TaskPlan | None
    ) -> Reading | None:
        """The planner's reading of *text*, or None when the planner does not read turns."""
        if not isinstance(planner, TurnReader):
            return None
        return planner.read_turn(self.state, text, environment, markers, plan)

    def take(self, reading: Reading) -> None:
        """The state after *reading* was acted on (a plan for its goal is shown, or its reply said)."""
        state = self.state
        if reading.act is Act.ASK:
            state.pending = reading.pending if reading.pending is not None else state.pending
        elif reading.act is Act.APPROVE:
            state.approved = True
        else:
            if reading.goal is not None or reading.act is not Act.CONFIRM:
                state.goal = reading.goal if reading.goal is not None else state.goal
            if reading.act in (Act.INSTRUCTION, Act.ANSWER, Act.FOLLOW_UP):
                state.goal = reading.goal
                state.instruction = reading.instruction or state.instruction
                state.moved = [] if reading.act is Act.INSTRUCTION else state.moved
            state.pending = reading.pending
            state.approved = False
            state.executed = False
        if reading.focus:
            state.focus = list(reading.focus)
        self.save()

    # ---- what happened outside the reader --------------------------------------------------
    def new_instruction(self, text: str) -> None:
        """A plan made from *text* by a planner that does not read turns: start afresh."""
        self.state = DialogueState(instruction=text)
        self.save()

    def approved(self) -> None:
        self.state.approved = True
        self.state.pending = None
        self.save()

    def ran(self, plan: TaskPlan, completed: int) -> None:
        """The first *completed* steps of *plan* ran: the objects they moved are the focus."""
        moved: list[str] = []
        for call in REGISTRY.parse_all(list(plan.task_cohesion.task_sequence[:completed])):
            if call.name in _MOVING and call.args and isinstance(call.args[0], str):
                moved.append(call.args[0])
        self.state.moved = list(dict.fromkeys(moved))
        if self.state.moved:
            self.state.focus = list(self.state.moved)
        self.state.executed = True
        self.state.approved = True
        self.save()

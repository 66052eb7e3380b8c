"""The conversation's state in a session, and one user turn read against it.

The state (:class:`~leracs.planning.dialogue_state.DialogueState`: the open question and
the slot it waits for, the objects in focus, what the last execution moved) is written to
the session's SQLite store after every change, so ``--resume`` and a restarted server go
on where they were. The Goal under discussion is the one the plan shown was made for
(``TaskPlan.intent``, stored with the plan).

A planner that reads turns (:class:`~leracs.planning.dialogue_state.TurnReader`, the
symbolic planner) gets every user turn with this state (:func:`dialogue_turn`); one that
does not (an LLM planner with its own conversation) gets the feedback as before, and the
state only follows the plans and executions.
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from typing import TYPE_CHECKING

from leracs.planning.dialogue_state import Act, DialogueState, Reading, TurnReader
from leracs.planning.plan import TaskPlan
from leracs.planning.registry import Planner
from leracs.robot.markers import MarkerMap
from leracs.robot.primitives import REGISTRY
from leracs.scene.environment import Environment
from leracs.session import replan
from leracs.session.events import Role, Turn, TurnKind
from leracs.session.machine import Action
from leracs.session.store import Store

if TYPE_CHECKING:
    from leracs.session.chat import ChatSession

log = logging.getLogger(__name__)

#: Primitives whose first argument is an object the robot moves (or opens).
_MOVING = ("pick", "push", "opendrawer")
PROMPT_PLAN = "Provide feedback for the instructions, or press Enter to approve."
PROMPT_QUESTION = "Answer the question, or give a new instruction."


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
            if reading.act is Act.INSTRUCTION:
                state.moved = []
            state.pending = reading.pending
            state.approved = False
            state.executed = False
        if reading.focus:
            state.focus = list(reading.focus)
        self.save()

    # ---- what happened outside the reader --------------------------------------------------
    def new_instruction(self) -> None:
        """A plan made from words by a planner that does not read turns: start afresh."""
        self.state = DialogueState()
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


# ---- one turn of the conversation -------------------------------------------------------
def dialogue_turn(session: ChatSession, text: str, review: bool = True) -> list[Turn]:
    """Read *text* through the session's planner (answer, edit, confirmation, approval,
    follow-up or instruction) and act on it. A turn that plans nothing keeps the plan, and
    so does an edit whose new plan has no steps where the plan shown had some: the reply
    says why, and the plan under review stays approvable."""
    assert session.environment is not None
    environment, markers, planner = session.environment, session.markers, session.components.planner
    previous, previous_id, previous_report = session.plan, session.plan_id, session.check_report
    reading = session.dialogue.read(planner, text, environment, markers, previous)
    assert reading is not None
    act = reading.act
    if act is Act.APPROVE:
        return session.approve(words=text)
    kind = TurnKind.FEEDBACK if review else TurnKind.INSTRUCTION
    data = {"on": "plan", "read_as": act.value} if review else {"read_as": act.value}
    turns = [session._say(Role.USER, kind, text, data)] if text else []
    if act in (Act.ASK, Act.CONFIRM):
        session.dialogue.take(reading)
        turns.append(session._say(Role.ROBOT, TurnKind.TEXT, reading.reply))
        turns.append(session._say(Role.ROBOT, TurnKind.TEXT, _prompt(previous)))
        return turns
    if act is Act.INSTRUCTION or not review:
        session.machine.check(Action.INSTRUCTION)
        if act is Act.INSTRUCTION and session.store.session(session.id).title.startswith("session "):
            session.store.update_session(session.id, title=text[:80])
        session.recoveries, session.goal, session.spots = 0, None, {}
        session._move(Action.INSTRUCTION)
    else:
        session.machine.check(Action.FEEDBACK)
        session._move(Action.FEEDBACK)
        session.goal, session.spots = None, {}
    make = _planning(session, reading, planner, environment, markers)
    try:
        plan: TaskPlan | None = make()
        failure: Exception | None = None
    except Exception as exc:  # a planner is a plug-in: _make_plan reports its failure
        plan, failure = None, exc
    lost = plan is None or not plan.task_cohesion.task_sequence
    had = review and previous is not None and bool(previous.task_cohesion.task_sequence)
    if lost and had and act is Act.EDIT and previous_report is not None and previous_report.summary.ok:
        # the edit cannot be planned: keep the plan under review rather than leave none to approve
        why = plan.question if plan is not None and plan.question else str(failure or "")
        why = why or "the changed goal cannot be planned"
        session.plan, session.plan_id, session.check_report = previous, previous_id, previous_report
        session._persist_state()
        turns.append(session._say(Role.ROBOT, TurnKind.TEXT, f"I kept the plan: {why}"))
        turns.append(session._say(Role.ROBOT, TurnKind.TEXT, PROMPT_PLAN))
        return turns
    if reading.reply and act is not Act.INSTRUCTION:
        turns.append(session._say(Role.ROBOT, TurnKind.TEXT, reading.reply, {"read_as": act.value}))
    session.dialogue.take(reading)

    def made() -> TaskPlan:
        if plan is None:
            raise failure if failure is not None else RuntimeError("no plan")
        return plan

    return turns + session._make_plan(made)


def _prompt(plan: TaskPlan | None) -> str:
    return PROMPT_PLAN if plan is not None and plan.task_cohesion.task_sequence else PROMPT_QUESTION


def _planning(
    session: ChatSession, reading: Reading, planner: Planner, environment: Environment, markers: MarkerMap
) -> Callable[[], TaskPlan]:
    """How to make the plan for *reading*: its goal where it has one to keep, else its words."""
    goal = reading.goal
    if reading.act in (Act.EDIT, Act.FOLLOW_UP) and goal is not None:
        previous = session.plan.intent if session.plan is not None else None
        words = (
            reading.instruction or (previous.instruction if previous is not None else "") or session.instruction_text
        )
        session.instruction_text = words

        def from_goal() -> TaskPlan:
            assert goal is not None
            plan = replan.plan_goal(planner, goal, environment, markers)
            if plan.intent is not None and words:  # keep the words the goal was read from
                plan = plan.with_intent(plan.intent.model_copy(update={"instruction": words}))
            return plan

        return from_goal
    said = reading.instruction
    session.instruction_text = said

    def from_words() -> TaskPlan:
        return planner.plan(said, environment, markers)

    return from_words

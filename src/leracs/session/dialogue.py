"""The conversation of a session: each user turn read against what was said so far.

A planner that reads turns (:class:`~leracs.planning.dialogue_state.TurnReader`, the
symbolic planner) gets every instruction and every word of feedback on a plan with the
session's dialogue state (:class:`~leracs.session.state.DialogueState`: the open question
and the slot it waits for, the objects in focus, what the last execution moved); the
Goal under discussion is the one the plan shown was made for (``TaskPlan.intent``). The
reading says what the turn is (an answer, an edit of the goal, a confirmation, an
approval in words, a follow-up, a new instruction) and :class:`Conversation` acts on it
through the session's :class:`~leracs.session.planning_turn.PlanningTurn`. A planner that
does not read turns (an LLM planner with its own conversation) gets the feedback as before.

The dialogue state is written to the session's SQLite store after every turn and every
execution, so ``--resume`` and a restarted server go on where they were.
"""

from __future__ import annotations

import logging
from collections.abc import Callable

from leracs.planning.dialogue_state import Act, Reading, TurnContext, TurnReader
from leracs.planning.plan import TaskPlan
from leracs.planning.registry import Planner
from leracs.robot.markers import MarkerMap
from leracs.scene.environment import Environment
from leracs.session import replan
from leracs.session.components import Components
from leracs.session.events import Role, Turn, TurnKind
from leracs.session.machine import Action
from leracs.session.planning_turn import PROMPT_PLAN, PlanningTurn
from leracs.session.state import SessionState
from leracs.session.transcript import Transcript

log = logging.getLogger(__name__)

PROMPT_QUESTION = "Answer the question, or give a new instruction."


class Conversation:
    """Reads each turn of a session whose planner reads turns, and acts on the reading."""

    def __init__(self, transcript: Transcript, state: SessionState, components: Components, planning: PlanningTurn):
        self.transcript = transcript
        self.state = state
        self.components = components
        self.planning = planning

    def reads(self) -> bool:
        """Whether the planner reads turns (else the session plans as before)."""
        return isinstance(self.components.planner, TurnReader)

    # ---- stored with the session -----------------------------------------------------
    def save(self) -> None:
        self.transcript.store.save_dialogue(self.transcript.session_id, self.state.dialogue.to_json())

    def load(self) -> None:
        data = self.transcript.store.dialogue(self.transcript.session_id)
        if not data:
            return
        try:
            self.state.dialogue.load_json(data)
        except ValueError as exc:  # a state written by another version: start afresh, keep the session
            log.warning("session %s: the stored dialogue state is not readable (%s)", self.transcript.session_id, exc)

    # ---- one turn --------------------------------------------------------------------
    def turn(self, text: str, review: bool = True) -> list[Turn]:
        """Read *text* (an instruction, or with *review* a turn on the plan under review) and
        act on it. A turn that plans nothing keeps the plan, and so does an edit whose new
        plan has no steps where the plan shown had some: the reply says why, and the plan
        under review stays approvable."""
        state, transcript, planner = self.state, self.transcript, self.components.planner
        assert state.environment is not None and isinstance(planner, TurnReader)
        environment, markers = state.environment, state.markers
        previous, previous_id, previous_report = state.plan, state.plan_id, state.check_report
        reading = planner.read_turn(state.dialogue.reader_state(), text, TurnContext(environment, markers, previous))
        act = reading.act
        if act is Act.APPROVE:
            state.machine.check(Action.APPROVE)
            turns = self.planning.approve(words=text)
            self.save()
            return turns
        kind = TurnKind.FEEDBACK if review else TurnKind.INSTRUCTION
        data = {"on": "plan", "read_as": act.value} if review else {"read_as": act.value}
        turns = [transcript.say(Role.USER, kind, text, data)] if text else []
        if act in (Act.ASK, Act.CONFIRM):
            if act is Act.ASK and reading.pending is not None:
                state.dialogue.asked(reading.pending)
            if reading.focus:
                state.dialogue.focus = list(reading.focus)
            self.save()
            turns.append(transcript.say(Role.ROBOT, TurnKind.TEXT, reading.reply))
            turns.append(transcript.say(Role.ROBOT, TurnKind.TEXT, _prompt(previous)))
            return turns
        if act is Act.INSTRUCTION or not review:
            state.machine.check(Action.INSTRUCTION)
            store, session_id = transcript.store, transcript.session_id
            if act is Act.INSTRUCTION and store.session(session_id).title.startswith("session "):
                store.update_session(session_id, title=text[:80])
            state.recoveries, state.goal, state.spots = 0, None, {}
            transcript.move(Action.INSTRUCTION)
        else:
            state.machine.check(Action.FEEDBACK)
            transcript.move(Action.FEEDBACK)
            state.goal, state.spots = None, {}
        make = self._planning(reading, planner, environment, markers)
        try:
            plan: TaskPlan | None = make()
            failure: Exception | None = None
        except Exception as exc:  # a planner is a plug-in: PlanningTurn.make reports its failure
            plan, failure = None, exc
        lost = plan is None or not plan.task_cohesion.task_sequence
        had = review and previous is not None and bool(previous.task_cohesion.task_sequence)
        if lost and had and act is Act.EDIT and previous_report is not None and previous_report.summary.ok:
            # the edit cannot be planned: keep the plan under review rather than leave none to approve
            why = plan.question if plan is not None and plan.question else str(failure or "")
            why = why or "the changed goal cannot be planned"
            state.plan, state.plan_id, state.check_report = previous, previous_id, previous_report
            transcript.persist()
            turns.append(transcript.say(Role.ROBOT, TurnKind.TEXT, f"I kept the plan: {why}"))
            turns.append(transcript.say(Role.ROBOT, TurnKind.TEXT, PROMPT_PLAN))
            return turns
        if reading.reply and act is not Act.INSTRUCTION:
            turns.append(transcript.say(Role.ROBOT, TurnKind.TEXT, reading.reply, {"read_as": act.value}))

        def made() -> TaskPlan:
            if plan is None:
                raise failure if failure is not None else RuntimeError("no plan")
            return plan

        turns += self.planning.make(made)
        state.dialogue.asked(reading.pending)  # after the plan is stored: its question is the one open
        if reading.act is Act.INSTRUCTION:
            state.dialogue.moved = []
        if reading.focus:
            state.dialogue.focus = list(reading.focus)
        self.save()
        return turns

    def _planning(
        self, reading: Reading, planner: Planner, environment: Environment, markers: MarkerMap
    ) -> Callable[[], TaskPlan]:
        """How to make the plan for *reading*: its goal where it has one to keep, else its words."""
        state = self.state
        goal = reading.goal
        if reading.act in (Act.EDIT, Act.FOLLOW_UP) and goal is not None:
            previous = state.plan.intent if state.plan is not None else None
            words = reading.instruction or (previous.instruction if previous is not None else "")
            words = words or state.instruction_text
            state.instruction_text = words

            def from_goal() -> TaskPlan:
                assert goal is not None
                plan = replan.plan_goal(planner, goal, environment, markers)
                if plan.intent is not None and words:  # keep the words the goal was read from
                    plan = plan.with_intent(plan.intent.model_copy(update={"instruction": words}))
                return plan

            return from_goal
        said = reading.instruction
        state.instruction_text = said

        def from_words() -> TaskPlan:
            return planner.plan(said, environment, markers)

        return from_words


def _prompt(plan: TaskPlan | None) -> str:
    return PROMPT_PLAN if plan is not None and plan.task_cohesion.task_sequence else PROMPT_QUESTION

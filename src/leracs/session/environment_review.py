"""The environment review of a chat session: the user corrects what the robot saw.

Feedback on the environment goes to the interpreter where it revises environments
(:class:`RevisingInterpreter`), otherwise to the rule-based
:func:`~leracs.session.corrections.revise_environment`; markers follow the revised
objects, and an interpreter that can (:class:`LocatingInterpreter`) finds the objects
whose marker is covered in its last snapshot. Each revision is stored and shown.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

from leracs.errors import LeracsError
from leracs.robot.markers import MarkerMap
from leracs.scene.environment import Environment
from leracs.session.corrections import revise_environment
from leracs.session.events import Role, Turn, TurnKind
from leracs.session.machine import Action
from leracs.session.marker_json import markers_follow, markers_to_json
from leracs.session.parts import SessionParts

PROMPT_ENVIRONMENT = "Feedback for environment (return empty if satisfied, type 'q' to quit)"
PROMPT_INSTRUCTION = "Environment approved. Enter task instructions."


@runtime_checkable
class RevisingInterpreter(Protocol):
    """An interpreter that revises its environment from the user's feedback."""

    def revise(self, environment: Environment, feedback: str) -> Environment: ...


@runtime_checkable
class LocatingInterpreter(Protocol):
    """An interpreter that finds, in its last snapshot, objects whose marker is covered."""

    def locate_covered(self, estimates: MarkerMap, environment: Environment) -> MarkerMap: ...


class EnvironmentReview(SessionParts):
    """Takes the user's feedback on, and approval of, the environment under review."""

    def feedback(self, feedback: str) -> list[Turn]:
        """Revise the environment with *feedback* (the machine allows it), store and show it."""
        state, transcript = self.state, self.transcript
        assert state.environment is not None
        turns = [transcript.say(Role.USER, TurnKind.FEEDBACK, feedback, {"on": "environment"})]
        interpreter = self.components.interpreter
        try:
            if isinstance(interpreter, RevisingInterpreter):
                revised = interpreter.revise(state.environment, feedback)
                changes = ["the interpreter revised the environment"]
            else:
                revision = revise_environment(state.environment, feedback)
                revised, changes = revision.environment, revision.changes
        except LeracsError as exc:
            turns.append(transcript.say(Role.ROBOT, TurnKind.ERROR, f"I could not apply that: {exc}"))
            turns.append(transcript.say(Role.ROBOT, TurnKind.TEXT, PROMPT_ENVIRONMENT))
            return turns
        state.environment = revised
        followed = markers_follow(state.markers, revised)
        estimated = {k: v for k, v in followed.items() if k not in state.markers}
        if estimated and isinstance(interpreter, LocatingInterpreter):
            followed.update(interpreter.locate_covered(estimated, revised))
        state.markers = followed
        state.environment_id = transcript.store.add_environment(
            transcript.session_id, "corrected", revised.to_thesis_dict(), markers_to_json(state.markers)
        )
        transcript.move(Action.FEEDBACK)
        left = state.machine.rounds_left()
        rounds = f"({left} feedback round{'s' if left != 1 else ''} left)"
        turns.append(transcript.say(Role.ROBOT, TurnKind.TEXT, "Changed: " + "; ".join(changes) + f". {rounds}"))
        data = {"environment": revised.to_thesis_dict(), "source": "corrected"}
        turns.append(transcript.say(Role.ROBOT, TurnKind.ENVIRONMENT, revised.dumps(), data))
        turns.append(transcript.say(Role.ROBOT, TurnKind.TEXT, PROMPT_ENVIRONMENT))
        return turns

    def approve(self, *, because: str = "") -> list[Turn]:
        """Approve the environment under review (the machine allows it); *because* replaces
        the prompt that follows."""
        transcript = self.transcript
        turns = [transcript.say(Role.USER, TurnKind.APPROVAL, "", {"on": "environment"})]
        transcript.move(Action.APPROVE)
        turns.append(transcript.say(Role.ROBOT, TurnKind.TEXT, because or PROMPT_INSTRUCTION))
        return turns

"""Environment interpretation: the annotated camera image -> an Environment.

A vision-capable chat model gets the thesis's environment prompts (role, format with the
STATE LIST, an example) and then the image, with the marker ids perception detected as a
hint. Its reply is read with :meth:`leracs.scene.Environment.loads` and checked: every
object has a state, every state names a listed entity, no marker is on two objects, and
(given the detected markers) every detected marker is on an object and no object carries
an undetected one. A reply that fails goes back to the model for at most ``max_repairs``
automatic repairs; the user's feedback continues the same conversation, at most
``max_feedback_rounds`` times (4 in the thesis).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from leracs.errors import LeracsError
from leracs.planning import prompts
from leracs.planning.chat.base import ChatImage, ChatReply
from leracs.planning.conversation import TurnKind
from leracs.planning.dialogue import RepairingDialogue, RoundOutcome, repairs_text
from leracs.planning.plan import task_plan_json_schema
from leracs.scene.environment import Environment


@dataclass(frozen=True, kw_only=True)
class EnvironmentOutcome(RoundOutcome):
    """What one interpretation (or feedback) round produced."""

    environment: Environment | None
    accepted: bool

    @property
    def ok(self) -> bool:
        return self.environment is not None and self.accepted


def environment_json_schema() -> dict[str, Any]:
    """The JSON schema of an Environment (the one inside the TaskPlan schema)."""
    return dict(task_plan_json_schema()["properties"]["environment_before"])


def environment_problems(environment: Environment, markers: Iterable[str] | None = None) -> list[str]:
    """Why *environment* cannot describe the table (empty when it can)."""
    out: list[str] = []
    listed = {str(e) for e in [*environment.assets, *environment.objects]}
    for obj in environment.objects:
        if str(obj) not in environment.object_states:
            out.append(f"{obj} has no state; give every object one state from the STATE LIST")
    for name, state in [*environment.asset_states.items(), *environment.object_states.items()]:
        if state.target is not None and str(state.target) not in listed:
            out.append(f"{name} is {state}, but {state.target} is not listed as an asset or object")
    carriers: dict[str, list[str]] = {}
    for obj in environment.objects:
        if obj.marker_id is not None:
            carriers.setdefault(obj.marker_id, []).append(str(obj))
    for marker_id, names in carriers.items():
        if len(names) > 1:
            out.append(f'marker "{marker_id}" is on {len(names)} objects ({", ".join(names)}); each marker is on one')
    if markers is not None:
        detected = {str(m) for m in markers}
        for marker_id in sorted(detected - set(carriers), key=_order):
            out.append(f'marker "{marker_id}" was detected in the image but no object carries it')
        for marker_id in sorted(set(carriers) - detected, key=_order):
            out.append(
                f'{carriers[marker_id][0]} carries marker "{marker_id}", which was not detected; '
                f"the detected markers are {', '.join(sorted(detected, key=_order)) or 'none'}"
            )
    return out


def _order(marker_id: str) -> tuple[int, str]:
    return (int(marker_id), "") if marker_id.isdigit() else (1 << 30, marker_id)


class Interpreter(RepairingDialogue[Environment]):
    """Describes the table in an image as an Environment, with a vision-capable chat model."""

    subject, first = "environment", "interpret an image first"
    per, start_again = "environment", "take a new snapshot and start again"

    #: The marker ids perception detected in the image (None: not given).
    markers: frozenset[str] | None = None
    _asked = False

    def _setup(self) -> list[str]:
        return prompts.interpreter_setup()

    def _system(self) -> str:
        return prompts.interpreter_system()

    def _schema(self) -> tuple[str, dict[str, Any]]:
        return "environment", environment_json_schema()

    def interpret(
        self, image: ChatImage | Path, markers: Iterable[str] | None = None, note: str = ""
    ) -> EnvironmentOutcome:
        """Describe the table in *image*; *markers* are the ids perception detected in it."""
        picture = image if isinstance(image, ChatImage) else ChatImage.from_file(Path(image))
        self.markers = None if markers is None else frozenset(str(m) for m in markers)
        self.feedback_rounds = 0
        self._asked = True
        ids = None if self.markers is None else sorted(self.markers, key=_order)
        return self._round(prompts.interpreter_query(ids, note), TurnKind.QUERY, (picture,))

    def feedback(self, text: str) -> EnvironmentOutcome:
        """Correct the last description with the user's feedback (same conversation)."""
        self._count_feedback(text)
        return self._round(prompts.interpreter_feedback(text), TurnKind.FEEDBACK, ())

    def _started(self) -> bool:
        return self._asked

    def _repair_prompt(self, problem: str) -> str:
        return prompts.interpreter_repair(problem)

    def _round(self, text: str, kind: TurnKind, images: tuple[ChatImage, ...]) -> EnvironmentOutcome:
        exchange = self._exchange(text, kind, images)
        question = ""
        if not exchange.accepted:
            last = exchange.problems[-1] if exchange.problems else "no reply"
            repairs = repairs_text(exchange.repairs)
            question = f"The environment could not be read after {repairs}: {last}. Please correct it."
        return EnvironmentOutcome(
            environment=exchange.value, accepted=exchange.accepted, question=question, **self._report(exchange)
        )

    def _evaluate(self, reply: ChatReply) -> tuple[Environment | None, str | None]:
        try:
            environment = Environment.loads(reply.text)
        except LeracsError as exc:
            return None, f"it is not a readable environment dictionary: {exc}"
        problems = environment_problems(environment, self.markers)
        if problems:
            return environment, "; ".join(problems)
        return environment, None

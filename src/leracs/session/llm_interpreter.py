"""The thesis's interpreter (``--interpreter openai`` or ``llamacpp``): a vision model reads
the annotated snapshot and writes the Environment; feedback continues its conversation.

Perception still finds the markers (their ids are drawn on the image the model sees and
listed in its query, and the robot moves by their positions); the model names the
objects and their states. When the model gives no usable environment, perception's
description is shown instead, with the model's question as a note.
"""

from __future__ import annotations

import numpy as np

from leracs.errors import LeracsError
from leracs.perception.camera import Frame
from leracs.planning.chat.base import ChatImage, ChatModel
from leracs.planning.chat.registry import ChatOptions, make_chat_model
from leracs.planning.interpreter import Interpreter as ModelInterpreter
from leracs.scene.environment import Environment, EnvironmentFormatError
from leracs.session.components import Observation
from leracs.session.perception_interpreter import PerceptionInterpreter
from leracs.session.rig import Rig


class LLMInterpreter:
    def __init__(self, model: ChatModel, name: str = "openai") -> None:
        self.name = name
        self.model = model
        self.perception = PerceptionInterpreter()
        self.reader = ModelInterpreter(model)

    @classmethod
    def named(cls, backend: str, options: ChatOptions | None = None) -> LLMInterpreter:
        return cls(make_chat_model(backend, options), backend)

    def observe(self, frame: Frame, rig: Rig) -> Observation:
        seen = self.perception.observe(frame, rig)
        self.reader = ModelInterpreter(self.model)  # a new snapshot starts a new conversation
        try:
            outcome = self.reader.interpret(ChatImage.from_rgb(seen.images["annotated"]), markers=list(seen.markers))
        except LeracsError as exc:  # the model's server failed (timeout, HTTP error): keep perception's
            seen.notes.append(f"The model could not be asked ({exc}); this environment is perception's.")
            return seen
        if outcome.ok and outcome.environment is not None:
            seen.environment, seen.source = outcome.environment, self.name
        else:
            why = outcome.question or "; ".join(outcome.problems) or "no environment in the reply"
            seen.notes.append(f"The model gave no usable environment ({why}); this one is perception's.")
        return seen

    def revise(self, environment: Environment, feedback: str) -> Environment:
        outcome = self.reader.feedback(feedback)
        if not outcome.ok or outcome.environment is None:
            why = outcome.question or "; ".join(outcome.problems) or "no environment in the reply"
            raise EnvironmentFormatError(f"the model could not revise the environment: {why}")
        return outcome.environment

    def detect(self, frame: Frame, environment: Environment) -> np.ndarray:
        return self.perception.detect(frame, environment)

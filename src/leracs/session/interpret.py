"""Interpreters: a camera frame to the Environment the user reviews (chosen by name).

* ``perception`` (default, offline): ArUco markers, colour and depth through
  :mod:`leracs.perception` give the Environment and the marker map.
* ``ground_truth``: the simulator's own state (the environment and marker positions the
  simulated rig knows), for runs that must not depend on perception; the images are
  still the camera's, with the detected marker ids drawn.
* ``openai`` / ``llamacpp``: the thesis's way, a vision model reads the annotated
  snapshot (:mod:`leracs.session.llm_interpreter`); it takes feedback in plain words.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from leracs.errors import UsageError
from leracs.perception.camera import Frame
from leracs.perception.markers import MarkerDetector, annotate, no_markers_message
from leracs.registry import BackendConfig, NoConfig, Registry
from leracs.scene.environment import Environment
from leracs.session.components import Interpreter, Observation
from leracs.session.rig import Rig


class GroundTruthInterpreter:
    """The simulator's environment and markers; the camera image annotated with the ids it shows."""

    name = "ground_truth"

    def __init__(self) -> None:
        self.detector = MarkerDetector()

    def observe(self, frame: Frame, rig: Rig) -> Observation:
        environment = rig.ground_truth()
        markers = rig.ground_truth_markers()
        if environment is None or markers is None:
            raise UsageError(f"the ground_truth interpreter needs a simulated robot; {rig.name} has no ground truth")
        detections = self.detector.detect(frame)
        notes = [] if detections else [no_markers_message(frame)]
        images = {"rgb": frame.rgb, "annotated": annotate(frame.rgb, detections)}
        seen = sorted({d.key for d in detections})
        return Observation(environment, markers, images, frame.camera, self.name, notes, seen)

    def detect(self, frame: Frame, environment: Environment) -> np.ndarray:
        from leracs.session.overlay import detection_overlay

        return detection_overlay(frame, environment)


class PerceptionConfig(BackendConfig):
    """The offline interpreter: *objects* is the object catalogue to expect (a JSON or YAML
    file, or a packaged name: thesis, tabletop, fuse_rack); None is the thesis's objects."""

    objects: str | None = None


def _perception(config: PerceptionConfig) -> Interpreter:
    from leracs.perception.catalogue import load_catalogue
    from leracs.perception.describe import SceneDescriber
    from leracs.session.perception_interpreter import PerceptionInterpreter

    if config.objects is None:
        return PerceptionInterpreter()
    return PerceptionInterpreter(SceneDescriber(catalogue=load_catalogue(config.objects)))


def _llm(backend: str) -> Callable[[NoConfig], Interpreter]:
    def make(config: NoConfig) -> Interpreter:
        from leracs.session.llm_interpreter import LLMInterpreter

        return LLMInterpreter.named(backend)

    return make


#: The registered interpreters; ``perception`` is the default.
INTERPRETERS: Registry[Interpreter] = Registry("interpreter")
INTERPRETERS.register("perception", _perception, config=PerceptionConfig)
INTERPRETERS.register("ground_truth", GroundTruthInterpreter)
INTERPRETERS.register("openai", _llm("openai"))
INTERPRETERS.register("llamacpp", _llm("llamacpp"))

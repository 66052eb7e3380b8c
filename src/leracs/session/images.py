"""The looks of a chat session: snapshot images and the detection overlay, as stored PNGs,
and each observation recorded as the session's current environment."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from leracs.errors import UsageError
from leracs.session.components import Observation
from leracs.session.events import ImageRef, Message, Role, Turn, TurnKind
from leracs.session.formatting import marker_text
from leracs.session.marker_json import markers_to_json, save_png
from leracs.session.parts import SessionParts


class Snapshots(SessionParts):
    """Records what the session sees: images under ``images/``, the environment in the store."""

    @property
    def folder(self) -> Path:
        return self.transcript.store.session_dir(self.transcript.session_id)

    def record(self, observation: Observation, role: str) -> list[Turn]:
        """Write the images and the environment of *observation*; returns the image turn."""
        state, transcript = self.state, self.transcript
        number = state.snapshots
        state.snapshots += 1
        images = self.write_all(number, observation)
        state.environment = observation.environment
        state.markers = dict(observation.markers)
        state.environment_id = transcript.store.add_environment(
            transcript.session_id, role, observation.environment.to_thesis_dict(), markers_to_json(observation.markers)
        )
        transcript.persist()
        text = f"Snapshot {number} from the {observation.camera} camera: {marker_text(observation)}."
        if observation.notes:
            text += " " + " ".join(observation.notes)
        turn = transcript.say(
            Role.ROBOT, TurnKind.IMAGE, text, {"snapshot": number, "images": images, "camera": observation.camera}
        )
        transcript.emit(Message(type="frame", session_id=transcript.session_id, images=images))
        return [turn]

    def show(self, observation: Observation) -> Turn:
        """Show the environment of *observation* in the chat."""
        environment = observation.environment
        data = {"environment": environment.to_thesis_dict(), "source": observation.source}
        return self.transcript.say(Role.ROBOT, TurnKind.ENVIRONMENT, environment.dumps(), data)

    def write_all(self, number: int, observation: Observation) -> dict[str, str]:
        return {kind: self.write(number, kind, image, observation.camera) for kind, image in observation.images.items()}

    def write(self, number: int, kind: str, image: np.ndarray, camera: str) -> str:
        """Save *image* as ``images/NUMBER_KIND.png`` and store its reference; its path in the session folder."""
        folder = self.folder / "images"
        folder.mkdir(parents=True, exist_ok=True)
        path = folder / f"{number}_{kind}.png"
        save_png(path, image)
        relative = str(path.relative_to(self.folder))
        reference = ImageRef(
            snapshot=number,
            kind=kind,
            path=relative,
            camera=camera,
            width=int(image.shape[1]),
            height=int(image.shape[0]),
        )
        self.transcript.store.add_image(self.transcript.session_id, reference)
        return relative

    def detect(self) -> list[Turn]:
        """Run detection: draw a box, label and mask per object of the current environment."""
        if self.state.environment is None:
            raise UsageError("no environment yet: take a snapshot first")
        host = self.components.host
        host.ensure_idle()
        environment = self.state.environment

        def work() -> tuple[np.ndarray, str]:
            frame = self.components.rig.frame()
            return self.components.interpreter.detect(frame, environment), frame.camera

        overlay, camera = host.call(work)
        number = max(self.state.snapshots - 1, 0)
        relative = self.write(number, "overlay", overlay, camera)
        return [
            self.transcript.say(
                Role.ROBOT,
                TurnKind.IMAGE,
                "Detection: the objects of the environment with their boxes, labels and masks.",
                {"snapshot": number, "images": {"overlay": relative}, "camera": camera},
            )
        ]

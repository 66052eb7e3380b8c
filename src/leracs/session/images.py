"""The images of a chat session: snapshot images and the detection overlay, as stored PNGs."""

from __future__ import annotations

import threading
from pathlib import Path
from typing import Any

import numpy as np

from leracs.errors import UsageError
from leracs.scene.environment import Environment
from leracs.session.components import Components, Observation
from leracs.session.events import ImageRef, Role, Turn, TurnKind
from leracs.session.marker_json import save_png
from leracs.session.store import Store


class ImagesMixin:
    """detect() and the image writing of :class:`~leracs.session.chat.ChatSession`."""

    id: str
    store: Store
    components: Components
    environment: Environment | None
    snapshots: int
    _lock: threading.RLock

    @property
    def folder(self) -> Path:
        return self.store.session_dir(self.id)

    def _say(self, role: Role, kind: TurnKind, text: str, data: dict[str, Any] | None = None) -> Turn:
        raise NotImplementedError

    def _write_images(self, number: int, observation: Observation) -> dict[str, str]:
        return {
            kind: self._write_image(number, kind, image, observation.camera)
            for kind, image in observation.images.items()
        }

    def _write_image(self, number: int, kind: str, image: np.ndarray, camera: str) -> str:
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
        self.store.add_image(self.id, reference)
        return relative

    def detect(self) -> list[Turn]:
        """Run detection: draw a box, label and mask per object of the current environment."""
        with self._lock:
            if self.environment is None:
                raise UsageError("no environment yet: take a snapshot first")
            host = self.components.host
            host.ensure_idle()
            environment = self.environment

            def work() -> tuple[np.ndarray, str]:
                frame = self.components.rig.frame()
                return self.components.interpreter.detect(frame, environment), frame.camera

            overlay, camera = host.call(work)
            number = max(self.snapshots - 1, 0)
            relative = self._write_image(number, "overlay", overlay, camera)
            return [
                self._say(
                    Role.ROBOT,
                    TurnKind.IMAGE,
                    "Detection: the objects of the environment with their boxes, labels and masks.",
                    {"snapshot": number, "images": {"overlay": relative}, "camera": camera},
                )
            ]

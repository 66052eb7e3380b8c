"""A table with no arm, read from its ground truth: the dialogue benchmark's world.

A :class:`TableRig` shows one setting's table as laid out (layout seed 0 by default); a
snapshot reads it exactly (:class:`TableInterpreter`). Nothing moves it but :meth:`TableRig.ran`,
which sets the table the symbolic model predicts after a plan. Conversations that are
judged on the goal they end with, not on motion, run on it in milliseconds.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np

from leracs.perception.camera import Frame
from leracs.planning.corpus.judge import scene_of
from leracs.planning.registry import Planner, make_planner
from leracs.robot.markers import MarkerMap
from leracs.scene.environment import Environment
from leracs.session.components import Observation
from leracs.session.service import ServiceConfig, SessionService


class TableRig:
    """One setting's table with a fixed top camera and no arm."""

    name = "table"
    world = None
    cameras = ("top",)
    camera = "top"

    def __init__(self, environment: Environment, markers: MarkerMap) -> None:
        self.environment, self.markers = environment, markers

    def ran(self, environment: Environment, markers: MarkerMap) -> None:
        """The table after a plan ran, as the symbolic model predicts it."""
        self.environment, self.markers = environment, markers

    def set_camera(self, name: str) -> None:
        self.camera = name

    def frame(self) -> Frame:
        return Frame(rgb=np.zeros((8, 8, 3), np.uint8), K=np.eye(3), camera="top")

    def survey(self) -> list[Frame]:
        return []

    def describe(self) -> str:
        return "a table with no arm, read from its ground truth"

    def close(self) -> None:
        pass


class TableInterpreter:
    """Reads the :class:`TableRig`'s table as it is (the ground truth)."""

    name = "table"

    def observe(self, frame: Frame, rig: TableRig) -> Observation:
        images = {"rgb": frame.rgb, "annotated": frame.rgb}
        return Observation(rig.environment, dict(rig.markers), images, frame.camera, self.name)

    def detect(self, frame: Frame, environment: Environment) -> np.ndarray:
        return frame.rgb


def table_service(
    root: Path, setting: str, planner: Planner | None = None, rig: TableRig | None = None
) -> SessionService:
    """A service in *root* on *setting*'s table (layout seed 0, or *rig*) with *planner*
    (default: a new ``symbolic`` planner)."""
    chosen = planner or make_planner("symbolic")
    factory: Callable[[str], Planner] = lambda name: chosen  # noqa: E731
    return SessionService(
        ServiceConfig(root=root, threaded=False, planner="symbolic"),
        rig=rig or TableRig(*scene_of(setting)),  # type: ignore[arg-type]
        planner_factory=factory,
        interpreter=TableInterpreter(),  # type: ignore[arg-type]
    )

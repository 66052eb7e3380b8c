"""A rig that shows one setting's table as it is laid out (no arm), for conversations that
end before anything runs; the plan's effects are not applied."""

from __future__ import annotations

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
    name = "table"
    world = None
    cameras = ("top",)
    camera = "top"

    def __init__(self, environment: Environment, markers: MarkerMap) -> None:
        self.environment, self.markers = environment, markers

    def set_camera(self, name: str) -> None:
        self.camera = name

    def frame(self) -> Frame:
        return Frame(rgb=np.zeros((8, 8, 3), np.uint8), K=np.eye(3), camera="top")

    def survey(self) -> list[Frame]:
        return []

    def describe(self) -> str:
        return "a table with no arm"

    def close(self) -> None:
        pass


class TableInterpreter:
    """Reads the TableRig's table (the ground truth)."""

    name = "table"

    def observe(self, frame: Frame, rig: TableRig) -> Observation:
        return Observation(rig.environment, dict(rig.markers), {"rgb": frame.rgb}, frame.camera, self.name)

    def detect(self, frame: Frame, environment: Environment) -> np.ndarray:
        return frame.rgb


def table_service(root: Path, setting: str, planner: Planner | None = None) -> SessionService:
    """A service on *setting*'s table (layout seed 0) with the symbolic planner."""
    chosen = planner or make_planner("symbolic")
    environment, markers = scene_of(setting)
    return SessionService(
        ServiceConfig(root=root, threaded=False, planner="symbolic"),
        rig=TableRig(environment, markers),  # type: ignore[arg-type]
        planner_factory=lambda name: chosen,
        interpreter=TableInterpreter(),  # type: ignore[arg-type]
    )

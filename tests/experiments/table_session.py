"""A chat session on a table with no arm: the symbolic planner and the real ChatSession,
the table read as it is (the ground truth) and a run applied through the symbolic model."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from leracs.perception.camera import Frame
from leracs.planning import forward
from leracs.planning.registry import make_planner
from leracs.robot.markers import MarkerMap
from leracs.scene.entities import Entity, State
from leracs.scene.environment import Environment, table_environment
from leracs.session.chat import ChatSession
from leracs.session.components import Observation
from leracs.session.service import ServiceConfig, SessionService


class TableRig:
    """A rig whose camera sees the table's true environment; nothing runs physically."""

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
    """Reads the TableRig's table as it is."""

    name = "table"

    def observe(self, frame: Frame, rig: TableRig) -> Observation:  # type: ignore[override]
        return Observation(rig.environment, dict(rig.markers), {"rgb": frame.rgb, "annotated": frame.rgb},
                           frame.camera, self.name)

    def detect(self, frame: Frame, environment: Environment) -> np.ndarray:
        return frame.rgb


def table_of(setting: str, seed: int = 0) -> tuple[Environment, MarkerMap, Any]:
    """The true environment and markers of a setting's layout (everything on the table)."""
    from leracs.scene.settings import make_layout

    layout = make_layout(setting, seed)
    states: dict[Entity, State] = {}
    env = table_environment([spec.entity for spec in layout.objects], states)
    return env, forward.markers_from_layout(layout), layout


def open_session(root: Path, setting: str = "simple", seed: int = 0) -> tuple[SessionService, ChatSession, TableRig]:
    """A session with the environment approved, waiting for the instruction."""
    env, markers, _ = table_of(setting, seed)
    rig = TableRig(env, markers)
    service = SessionService(
        ServiceConfig(root=root, threaded=False, planner="symbolic"),
        rig=rig,  # type: ignore[arg-type]
        planner_factory=make_planner,
        interpreter=TableInterpreter(),  # type: ignore[arg-type]
    )
    session = service.create_session()
    session.snapshot()
    session.approve()
    return service, session, rig

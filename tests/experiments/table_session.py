"""A chat session on a table with no arm (:mod:`leracs.experiments.table_rig`): the symbolic
planner and the real ChatSession, the table read as it is and a run applied through the
symbolic model."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from leracs.experiments.table_rig import TableRig, table_service
from leracs.planning import forward
from leracs.robot.markers import MarkerMap
from leracs.scene.entities import Entity, State
from leracs.scene.environment import Environment, table_environment
from leracs.session.chat import ChatSession
from leracs.session.service import SessionService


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
    service = table_service(root, setting, rig=rig)
    session = service.create_session()
    session.snapshot()
    session.approve()
    return service, session, rig

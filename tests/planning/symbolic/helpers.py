"""Scenes for the offline-planner tests: Environment + marker map from a setting's Layout."""

from __future__ import annotations

import os
from pathlib import Path

from leracs.planning.symbolic import markers_from_layout
from leracs.robot.markers import MarkerMap
from leracs.scene.entities import Entity, State, StateKind
from leracs.scene.environment import Environment, table_environment
from leracs.scene.layout import Layout
from leracs.scene.settings import make_layout

PRIMITIVES_OF_THE_REGISTRY = {
    "all_update",
    "init_constraints",
    "move_camera_state_low",
    "move_to_marker",
    "grasp",
    "pick",
    "place",
    "push",
    "opendrawer",
    "hand_over",
}


def environment_of(layout: Layout) -> Environment:
    """The ground-truth Environment of *layout*: everything on the table, holders closed,
    the fuse rack's bus bars on its rail (as thesis App. 9 lists them)."""
    entities = [spec.entity for spec in layout.objects]
    states: dict[Entity, State] = {}
    rail = next((s.entity for s in layout.objects if s.name == "fuse_rail"), None)
    for spec in layout.objects:
        if spec.name == "fuse_holder":
            states[spec.entity] = State(kind=StateKind.CLOSED)
        elif spec.name == "bus_bars" and rail is not None:
            states[spec.entity] = State.on(rail)
    return table_environment(entities, states)


def scene(setting: str, seed: int = 0) -> tuple[Environment, MarkerMap]:
    layout = make_layout(setting, seed)
    return environment_of(layout), markers_from_layout(layout)


def persona_file() -> Path:
    """The 50 persona instructions (thesis Table 6); LERACS_DATA_DIR overrides the folder."""
    folder = os.environ.get("LERACS_DATA_DIR")
    base = Path(folder) if folder else Path(__file__).resolve().parents[3].parent / "shared" / "data"
    return base / "persona_instructions_simple.tsv"

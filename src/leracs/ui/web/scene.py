"""The environment as a table for the page: one row per object, with corrections.

Each row names the object, its colour, kind, marker id and state, and offers the
corrections that make sense for it. A correction is the feedback *sentence* the chat
understands (:mod:`leracs.session.corrections`), e.g. ``marker 3 is the red rectangle``
for "this is not a cube"; the page sends it as feedback, so it shows in the chat and is
applied exactly as if it had been typed.
"""

from __future__ import annotations

from typing import Any

from pydantic import BaseModel

from leracs.scene.entities import COLOURS, Entity, StateKind
from leracs.scene.environment import Environment

#: Kinds offered when a block's kind is wrong (the offline interpreter confuses these).
BLOCK_KINDS = ("cube", "rectangle")


class Correction(BaseModel):
    label: str  # what the page shows, e.g. "kind: rectangle"
    feedback: str  # the sentence sent as feedback


class EnvironmentRow(BaseModel):
    object: str  # the thesis's name, e.g. <red_cube(marker_id:"3")>
    name: str  # red_cube
    colour: str | None
    kind: str
    marker_id: str | None
    state: str  # the thesis's state text, e.g. on_something(<table>)
    state_words: str  # e.g. "on the table"
    position_m: list[float] | None = None
    corrections: list[Correction]


def _words(entity: Entity, environment: Environment) -> str:
    """How a sentence names *entity*: "the red case" when that is unique, else "marker N"."""
    if entity.marker_id is None:
        return "the " + entity.name.replace("_", " ")
    same = [o for o in environment.objects if o.name == entity.name]
    return "the " + entity.name.replace("_", " ") if len(same) == 1 else f"marker {entity.marker_id}"


def _state_words(environment: Environment, entity: Entity) -> str:
    state = environment.state_of(entity)
    if state is None:
        return "unknown"
    if state.kind is StateKind.INSIDE_HAND:
        return "in the hand"
    if state.target is not None:
        where = "on" if state.kind is StateKind.ON_SOMETHING else "in"
        return f"{where} {_words(state.target, environment)}"
    return state.kind.value


def _corrections(environment: Environment, entity: Entity) -> list[Correction]:
    if entity.marker_id is None:
        return []
    subject = f"marker {entity.marker_id}"
    out: list[Correction] = []
    colour = entity.colour
    if entity.kind in BLOCK_KINDS:
        for kind in BLOCK_KINDS:
            if kind != entity.kind:
                name = f"{colour} {kind}" if colour else kind
                out.append(Correction(label=f"not a {entity.kind}: a {kind}", feedback=f"{subject} is the {name}"))
    for other in COLOURS:
        if colour is not None and other != colour:
            name = f"{other} {entity.kind.replace('_', ' ')}"
            out.append(Correction(label=f"colour: {other}", feedback=f"{subject} is the {name}"))
    current = _state_words(environment, entity)
    places = ["on the table"] + [
        f"in {_words(o, environment)}" for o in environment.objects if o.kind == "case" and o != entity
    ]
    if entity.kind != "case":
        for place in places:
            if place != current:
                out.append(Correction(label=f"state: {place}", feedback=f"{subject} is {place}"))
    out.append(Correction(label="not there", feedback=f"remove {subject}"))
    return out


def environment_rows(environment: Environment, markers: dict[str, Any] | None = None) -> list[EnvironmentRow]:
    """One row per object of *environment*; *markers* is the marker map as JSON (positions)."""
    rows = []
    for entity in environment.objects:
        state = environment.state_of(entity)
        marker = (markers or {}).get(entity.marker_id or "")
        rows.append(
            EnvironmentRow(
                object=str(entity),
                name=entity.name,
                colour=entity.colour,
                kind=entity.kind,
                marker_id=entity.marker_id,
                state="" if state is None else str(state),
                state_words=_state_words(environment, entity),
                position_m=None if marker is None else [round(float(v), 4) for v in marker["position_m"]],
                corrections=_corrections(environment, entity),
            )
        )
    return rows

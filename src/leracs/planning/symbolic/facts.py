"""Small facts the offline planner's parts share: what an object stands on or in, how far
apart two markers are, and the thesis's call pattern for a push."""

from __future__ import annotations

from collections.abc import Sequence

from leracs.planning.symbolic import geometry
from leracs.robot.calls import Call
from leracs.robot.markers import MarkerMap
from leracs.scene.environment import Environment


def state_target(environment: Environment, marker_id: str) -> str | None:
    """The marker id of what the object with *marker_id* stands on or in (None: the table,
    the hand, or no marker)."""
    entity = environment.by_marker(marker_id)
    state = environment.object_states.get(str(entity)) if entity is not None else None
    if state is None or state.target is None:
        return None
    return state.target.marker_id


def distance_between(markers: MarkerMap | None, a: str, b: str) -> float:
    """Distance (m) between two markers on the table plane; 0 when either is not in the map."""
    if markers is None or a not in markers or b not in markers:
        return 0.0
    return geometry.distance_m(markers[a], markers[b])


def push_call(marker_id: str, directions: Sequence[str]) -> list[Call]:
    """``move_to_marker``, ``grasp("open")``, ``push`` (the thesis's pattern for one push)."""
    return [
        Call("move_to_marker", (marker_id,)),
        Call("grasp", ("open",)),
        Call("push", (marker_id, tuple(directions))),
    ]


def hidden_ids(environment: Environment, markers: MarkerMap | None) -> frozenset[str]:
    """Marker ids of the environment's objects that the marker map lacks (none without a map):
    the robot cannot move to them (e.g. an object the user added whose marker was not seen)."""
    if markers is None:
        return frozenset()
    return frozenset(m for m in environment.marker_ids() if m not in markers)

"""The symbolic state a plan is checked against: what each primitive needs and changes.

The state follows the thesis's vocabulary: the Environment's object states, plus what the
hand holds, whether the gripper is open, and above which marker it is. Every primitive
declares its preconditions and effects on this state (see :mod:`leracs.robot.primitives`);
the plan checker runs them step by step without moving anything.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from leracs.scene.entities import Entity, State, StateKind
from leracs.scene.environment import Environment

GRASPABLE_KINDS = ("cube", "block", "rectangle", "dummy_fuse", "fuse")
CONTAINER_CAPACITY = {"case": 2, "fuse_holder": 1}


@dataclass
class SymbolicState:
    """Mutable state during a dry run of a plan."""

    environment: Environment
    states: dict[str, State] = field(default_factory=dict)
    held: str | None = None
    gripper_open: bool | None = None
    at: str | None = None
    updated: bool = False
    constrained: bool = False
    previous: str | None = None

    @classmethod
    def start(cls, environment: Environment) -> SymbolicState:
        state = cls(environment=environment, states=dict(environment.object_states))
        held = environment.held()
        state.held = held.marker_id if held is not None else None
        return state

    # ---- lookups ------------------------------------------------------------------
    def entity(self, marker_id: str) -> Entity | None:
        return self.environment.by_marker(marker_id)

    def known_markers(self) -> list[str]:
        return self.environment.marker_ids()

    def state_of(self, marker_id: str) -> State | None:
        entity = self.entity(marker_id)
        return None if entity is None else self.states.get(str(entity))

    def set_state(self, marker_id: str, state: State) -> None:
        entity = self.entity(marker_id)
        if entity is not None:
            self.states[str(entity)] = state

    def things_on(self, marker_id: str) -> list[Entity]:
        """Objects standing on or inside the object with *marker_id*."""
        target = self.entity(marker_id)
        if target is None:
            return []
        return [
            obj
            for obj in self.environment.objects
            if (s := self.states.get(str(obj))) is not None
            and s.target == target
            and s.kind in (StateKind.ON_SOMETHING, StateKind.INSIDE_SOMETHING)
        ]

    def environment_now(self) -> Environment:
        return self.environment.model_copy(update={"object_states": dict(self.states)})


def is_graspable(entity: Entity) -> bool:
    return entity.kind in GRASPABLE_KINDS


def capacity(entity: Entity) -> int | None:
    """How many objects fit inside *entity*; None when it is not a container."""
    return CONTAINER_CAPACITY.get(entity.kind)

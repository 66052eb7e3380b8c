"""The Environment: the thesis's symbolic description of the table.

``assets`` are things the arm does not manipulate (table, floor), ``objects`` are things
it does (blocks, cases, fuse parts); each has one state from the STATE LIST. The JSON form
is the thesis's own (App. 6.1.2-6.1.3, Fig. 17, App. 9); :meth:`Environment.loads` also
reads its quirks (states given as a list of one-key dicts, keys without angle brackets,
escaped quotes, duplicate keys, a wrapping ``{"environment": ...}``).
"""

from __future__ import annotations

import json
from typing import Any

from pydantic import BaseModel, ConfigDict, field_validator, model_validator

from leracs.errors import LeracsError
from leracs.scene import jsonish
from leracs.scene.entities import Entity, State, StateKind


class EnvironmentFormatError(LeracsError):
    """An environment description that cannot be read or is inconsistent."""


def _states(value: Any) -> dict[str, State]:
    if value is None:
        return {}
    items: list[tuple[Any, Any]] = []
    if isinstance(value, dict):
        items = list(value.items())
    elif isinstance(value, list):
        for entry in value:
            if not isinstance(entry, dict):
                raise EnvironmentFormatError(f"a state entry must be {{entity: state}}, got {entry!r}")
            items.extend(entry.items())
    else:
        raise EnvironmentFormatError(f"states must be a dictionary, got {type(value).__name__}")
    out: dict[str, State] = {}
    for key, state in items:
        entity = key if isinstance(key, Entity) else Entity.parse(str(key))
        out[str(entity)] = state if isinstance(state, State) else State.parse(str(state))
    return out


class Environment(BaseModel):
    """Assets and objects with their states; entity keys are canonical entity strings."""

    model_config = ConfigDict(frozen=True)

    assets: list[Entity]
    asset_states: dict[str, State]
    objects: list[Entity]
    object_states: dict[str, State]

    @model_validator(mode="before")
    @classmethod
    def _unwrap(cls, value: Any) -> Any:
        if isinstance(value, dict) and set(value) == {"environment"}:
            return value["environment"]
        return value

    @field_validator("asset_states", "object_states", mode="before")
    @classmethod
    def _read_states(cls, value: Any) -> dict[str, State]:
        return _states(value)

    @model_validator(mode="after")
    def _keys_are_known(self) -> Environment:
        for field, names in (("asset_states", self.assets), ("object_states", self.objects)):
            known = {str(e) for e in names} | {str(e) for e in self.assets + self.objects}
            for key in getattr(self, field):
                if key not in known:
                    raise EnvironmentFormatError(
                        f"{field} names {key}, which is not listed; listed: " + ", ".join(sorted(known))
                    )
        return self

    # ---- reading and writing ------------------------------------------------------
    @classmethod
    def loads(cls, text: str) -> Environment:
        """Read an environment from text as the thesis and its models wrote it."""
        try:
            data = jsonish.loads(text)
            return cls.model_validate(data)
        except LeracsError:
            raise
        except ValueError as exc:  # pydantic's ValidationError is a ValueError
            raise EnvironmentFormatError(f"not an environment: {_first_error(exc)}") from None

    def to_thesis_dict(self) -> dict[str, Any]:
        """The thesis's dictionary form (entity strings, state strings)."""
        return {
            "assets": [str(a) for a in self.assets],
            "asset_states": {k: str(v) for k, v in self.asset_states.items()},
            "objects": [str(o) for o in self.objects],
            "object_states": {k: str(v) for k, v in self.object_states.items()},
        }

    def dumps(self, indent: int | None = 2) -> str:
        return json.dumps(self.to_thesis_dict(), indent=indent)

    # ---- queries ------------------------------------------------------------------
    def state_of(self, entity: Entity | str) -> State | None:
        key = str(entity if isinstance(entity, Entity) else Entity.parse(entity))
        return self.object_states.get(key, self.asset_states.get(key))

    def by_marker(self, marker_id: str | int) -> Entity | None:
        wanted = str(marker_id)
        return next((o for o in self.objects if o.marker_id == wanted), None)

    def marker_ids(self) -> list[str]:
        return sorted(o.marker_id for o in self.objects if o.marker_id is not None)

    def held(self) -> Entity | None:
        """The object in the robot's hand, if any."""
        for obj in self.objects:
            state = self.object_states.get(str(obj))
            if state is not None and state.kind is StateKind.INSIDE_HAND:
                return obj
        return None

    def with_states(self, changes: dict[Entity, State]) -> Environment:
        """A copy with the given object states replaced."""
        states = dict(self.object_states)
        for entity, state in changes.items():
            states[str(entity)] = state
        return self.model_copy(update={"object_states": states})

    def canonical(self) -> Environment:
        """Objects sorted by name and id, so two descriptions compare equal by content."""
        objects = sorted(self.objects)
        return Environment(
            assets=list(self.assets),
            asset_states=dict(sorted(self.asset_states.items())),
            objects=objects,
            object_states={str(o): self.object_states[str(o)] for o in objects if str(o) in self.object_states},
        )

    def same_as(self, other: Environment, *, case_on_equals_inside: bool = True) -> bool:
        """True when both list the same objects in the same states.

        With ``case_on_equals_inside``, ``on_something(<x_case>)`` and
        ``inside_something(<x_case>)`` count as the same (the thesis's own examples write
        the former for a block in a case).
        """
        return not self.differences(other, case_on_equals_inside=case_on_equals_inside)

    def differences(self, other: Environment, *, case_on_equals_inside: bool = True) -> list[str]:
        """Human-readable differences from *self* (expected) to *other* (observed)."""
        out: list[str] = []
        mine = {str(o) for o in self.objects}
        theirs = {str(o) for o in other.objects}
        out += [f"{name} is missing" for name in sorted(mine - theirs)]
        out += [f"{name} is not expected" for name in sorted(theirs - mine)]
        for name in sorted(mine & theirs):
            a, b = self.object_states.get(name), other.object_states.get(name)
            if _norm(a, case_on_equals_inside) != _norm(b, case_on_equals_inside):
                out.append(f"{name}: expected {a}, observed {b}")
        return out


def _norm(state: State | None, merge: bool) -> str:
    if state is None:
        return "none"
    if (
        merge
        and state.kind is StateKind.ON_SOMETHING
        and state.target is not None
        and state.target.kind.endswith("case")
    ):
        return str(State.inside(state.target))
    return str(state)


def _first_error(exc: Exception) -> str:
    errors = getattr(exc, "errors", None)
    if callable(errors):
        first = errors()[0]
        where = ".".join(str(p) for p in first.get("loc", ()))
        return f"{where}: {first.get('msg')}" if where else str(first.get("msg"))
    return str(exc)


def table_environment(objects: list[Entity], states: dict[Entity, State] | None = None) -> Environment:
    """An environment with the thesis's assets (table on the floor) and the given objects."""
    table, floor = Entity(name="table"), Entity(name="floor")
    states = states or {}
    return Environment(
        assets=[table, floor],
        asset_states={str(table): State.on(floor)},
        objects=list(objects),
        object_states={str(o): states.get(o, State.on(table)) for o in objects},
    )

"""Entity names and states in the thesis's notation.

An entity is written ``<red_cube(marker_id:"3")>`` (an object with its ArUco marker id)
or ``<table>``; a state is ``on_something(<table>)``, ``inside_something(<red_case(...)>)``,
``inside_hand()``, ``open()`` or ``closed()``. The reader also takes the variants the
thesis and its models printed: ``marker_id:3``, ``marker_id:\\"3\\"``, backticks, a
missing pair of angle brackets.
"""

from __future__ import annotations

import re
from enum import StrEnum
from functools import total_ordering
from typing import Any, Self

from pydantic import BaseModel, ConfigDict, model_serializer, model_validator

from leracs.errors import LeracsError

COLOURS = ("red", "blue", "yellow", "green", "orange", "purple", "white", "black", "grey")


class EntityNameError(LeracsError):
    """Text that is not an entity name or state in the thesis notation."""


_ENTITY = re.compile(
    r"""^\s*<?\s*
    (?P<name>[A-Za-z][A-Za-z0-9_ \-]*?)\s*
    (?:\(\s*marker_id\s*[:=]\s*[\\"'`]*\s*(?P<marker>[A-Za-z0-9]+)\s*[\\"'`]*\s*\))?
    \s*>?\s*$""",
    re.VERBOSE,
)


class Notation(BaseModel):
    """A frozen model written as text in the thesis's notation: it is read from that text
    (:meth:`parse`) wherever a model is expected, and serialised as ``str(self)``."""

    model_config = ConfigDict(frozen=True)

    @model_validator(mode="before")
    @classmethod
    def _from_text(cls, value: Any) -> Any:
        if isinstance(value, str):
            parsed = cls.parse(value)
            return {name: getattr(parsed, name) for name in type(parsed).model_fields}
        return value

    @classmethod
    def parse(cls, text: str) -> Self:
        raise NotImplementedError

    @model_serializer
    def _to_text(self) -> str:
        return str(self)


@total_ordering
class Entity(Notation):
    """A named thing on the table; ``marker_id`` is the ArUco id as a string, if any."""

    name: str
    marker_id: str | None = None

    @classmethod
    def parse(cls, text: str) -> Self:
        """Read ``<red_cube(marker_id:"3")>`` and its variants."""
        match = _ENTITY.match(text)
        if not match:
            raise EntityNameError(f'not an entity name: {text!r}; expected <name> or <name(marker_id:"N")>')
        name = re.sub(r"[\s\-]+", "_", match.group("name").strip()).lower()
        return cls(name=name, marker_id=match.group("marker"))

    def __str__(self) -> str:
        if self.marker_id is None:
            return f"<{self.name}>"
        return f'<{self.name}(marker_id:"{self.marker_id}")>'

    def __lt__(self, other: object) -> bool:
        if not isinstance(other, Entity):
            return NotImplemented
        return (self.name, self.marker_id or "") < (other.name, other.marker_id or "")

    def __hash__(self) -> int:
        return hash((self.name, self.marker_id))

    @property
    def colour(self) -> str | None:
        """The colour word the name starts with (``red`` of ``red_cube``), if any."""
        head = self.name.split("_", 1)[0]
        return head if head in COLOURS else None

    @property
    def kind(self) -> str:
        """The name without its colour (``cube`` of ``red_cube``)."""
        parts = self.name.split("_", 1)
        return parts[1] if len(parts) == 2 and parts[0] in COLOURS else self.name


class StateKind(StrEnum):
    """The thesis's STATE LIST."""

    ON_SOMETHING = "on_something"
    INSIDE_SOMETHING = "inside_something"
    INSIDE_HAND = "inside_hand"
    OPEN = "open"
    CLOSED = "closed"

    @property
    def takes_target(self) -> bool:
        return self in (StateKind.ON_SOMETHING, StateKind.INSIDE_SOMETHING)


_STATE = re.compile(r"^\s*(?P<kind>[a-z_]+)\s*\(\s*(?P<arg>.*?)\s*\)\s*$", re.DOTALL)


class State(Notation):
    """One state from the STATE LIST, with its target entity where it takes one."""

    kind: StateKind
    target: Entity | None = None

    @model_validator(mode="after")
    def _target_matches_kind(self) -> State:
        if self.kind.takes_target and self.target is None:
            raise EntityNameError(f"{self.kind.value}() needs an entity, e.g. {self.kind.value}(<table>)")
        if not self.kind.takes_target and self.target is not None:
            raise EntityNameError(f"{self.kind.value}() takes no entity")
        return self

    @classmethod
    def parse(cls, text: str) -> Self:
        """Read ``on_something(<table>)`` and friends."""
        match = _STATE.match(text)
        allowed = ", ".join(f"{k.value}()" for k in StateKind)
        if not match:
            raise EntityNameError(f"not a state: {text!r}; allowed: {allowed}")
        try:
            kind = StateKind(match.group("kind"))
        except ValueError:
            raise EntityNameError(f"unknown state {match.group('kind')}(); allowed: {allowed}") from None
        arg = match.group("arg")
        target = Entity.parse(arg) if arg else None
        return cls(kind=kind, target=target)

    def __str__(self) -> str:
        return f"{self.kind.value}({self.target if self.target is not None else ''})"

    @classmethod
    def on(cls, target: Entity) -> State:
        return cls(kind=StateKind.ON_SOMETHING, target=target)

    @classmethod
    def inside(cls, target: Entity) -> State:
        return cls(kind=StateKind.INSIDE_SOMETHING, target=target)

    @classmethod
    def held(cls) -> State:
        return cls(kind=StateKind.INSIDE_HAND)

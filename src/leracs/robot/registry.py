"""The primitive registry: every motion primitive, registered once with its metadata.

A primitive is a function running on an :class:`~leracs.robot.context.ExecutionContext`
plus metadata: name, typed arguments, the one-line description prompts show, and its
preconditions and effects on the :class:`~leracs.robot.symbolic.SymbolicState` (used to
check plans before anything moves). Nothing else in the code lists primitives by hand.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from enum import StrEnum
from typing import TYPE_CHECKING, Any

from leracs.errors import LeracsError
from leracs.robot.calls import Call, read_call
from leracs.robot.symbolic import SymbolicState

if TYPE_CHECKING:
    from leracs.robot.context import ExecutionContext


class PrimitiveError(LeracsError):
    """A step names an unknown primitive or passes arguments it does not take."""


DIRECTIONS = ("forward", "backward", "left", "right")
GRASP_COMMANDS = ("open", "close")


class ArgType(StrEnum):
    MARKER_ID = "marker_id"
    DIRECTION = "direction"
    DIRECTIONS = "direction_or_list"
    GRASP_COMMAND = "grasp_command"


@dataclass(frozen=True)
class ArgSpec:
    name: str
    type: ArgType

    def coerce(self, value: Any, primitive: str) -> str | tuple[str, ...]:
        where = f"{primitive}(): argument {self.name}"
        if self.type is ArgType.MARKER_ID:
            if isinstance(value, bool) or not isinstance(value, (str, int)):
                raise PrimitiveError(f'{where} must be a marker id string such as "3", got {value!r}')
            text = str(value).strip()
            if not text.isdigit():
                raise PrimitiveError(f'{where} must be a marker id such as "3", got {value!r}')
            return str(int(text))
        if self.type is ArgType.GRASP_COMMAND:
            if value not in GRASP_COMMANDS:
                raise PrimitiveError(f"{where} must be one of {', '.join(GRASP_COMMANDS)}, got {value!r}")
            return str(value)
        items = [value] if isinstance(value, str) else value
        if not isinstance(items, list) or not items or (self.type is ArgType.DIRECTION and len(items) != 1):
            raise PrimitiveError(f"{where} must be a direction or a list of directions ({', '.join(DIRECTIONS)})")
        bad = [d for d in items if d not in DIRECTIONS]
        if bad:
            raise PrimitiveError(f"{where}: unknown direction {bad[0]!r}; allowed: {', '.join(DIRECTIONS)}")
        return tuple(str(d) for d in items)


Pre = Callable[[SymbolicState, Call], list[str]]
Effect = Callable[[SymbolicState, Call], None]
Run = Callable[["ExecutionContext", Call], None]


def _no_pre(state: SymbolicState, call: Call) -> list[str]:
    return []


def _no_effect(state: SymbolicState, call: Call) -> None:
    return None


@dataclass(frozen=True)
class Primitive:
    name: str
    args: tuple[ArgSpec, ...]
    description: str
    run: Run
    preconditions: Pre = _no_pre
    effects: Effect = _no_effect
    tags: frozenset[str] = field(default_factory=frozenset)

    @property
    def signature(self) -> str:
        return f"{self.name}({', '.join(a.name for a in self.args)})"


class PrimitiveRegistry:
    """Primitives by name, in registration order."""

    def __init__(self) -> None:
        self._items: dict[str, Primitive] = {}

    def register(
        self,
        name: str,
        *,
        args: tuple[ArgSpec, ...] = (),
        description: str | None = None,
        preconditions: Pre = _no_pre,
        effects: Effect = _no_effect,
        tags: tuple[str, ...] = (),
    ) -> Callable[[Run], Run]:
        """Decorator: ``@REGISTRY.register("pick", args=(...))``; the line that prompts show
        is *description*, or else the docstring of the decorated function on one line."""

        def wrap(run: Run) -> Run:
            if name in self._items:
                raise PrimitiveError(f"primitive {name}() is registered twice")
            text = description or " ".join((run.__doc__ or "").split())
            if not text:
                raise PrimitiveError(f"primitive {name}() has no description (a docstring or description=)")
            self._items[name] = Primitive(name, args, text, run, preconditions, effects, frozenset(tags))
            return run

        return wrap

    def __iter__(self) -> Iterator[Primitive]:
        return iter(self._items.values())

    def __contains__(self, name: object) -> bool:
        return name in self._items

    def names(self) -> list[str]:
        return list(self._items)

    def get(self, name: str) -> Primitive:
        try:
            return self._items[name]
        except KeyError:
            raise PrimitiveError(f"unknown primitive {name}(); known: {', '.join(self._items)}") from None

    def parse(self, text: str) -> Call:
        """Read one task-sequence step into a validated :class:`Call` (never eval)."""
        name, raw = read_call(text)
        return self._call(name, list(raw), text)

    def validate(self, call: Call) -> Call:
        """*call* checked and normalised as :meth:`parse` checks a step (for calls a planner
        builds, with no round trip through text)."""
        raw = [list(arg) if isinstance(arg, tuple) else arg for arg in call.args]
        return self._call(call.name, raw, str(call))

    def _call(self, name: str, raw: list[Any], text: str) -> Call:
        primitive = self.get(name)
        if len(raw) != len(primitive.args):
            want = len(primitive.args)
            raise PrimitiveError(
                f"{primitive.signature} takes {want} argument{'s' if want != 1 else ''}, "
                f"got {len(raw)} in {text.strip()!r}"
            )
        return Call(
            name,
            tuple(spec.coerce(value, name) for spec, value in zip(primitive.args, raw, strict=True)),
        )

    def parse_all(self, steps: list[str]) -> list[Call]:
        out = []
        for index, step in enumerate(steps):
            try:
                out.append(self.parse(step))
            except LeracsError as exc:
                raise PrimitiveError(f"step {index + 1}: {exc}") from None
        return out

    def action_list(self) -> str:
        """The ROBOT ACTION LIST as prompts show it: one line per primitive."""
        return "\n".join(f"{p.signature}: {p.description}" for p in self)

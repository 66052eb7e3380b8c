"""Goals: what must hold when a plan is done, the planners' common contract (LLM+P format).

A :class:`Goal` is an ordered list of literals over marker ids, e.g. ``inside(3, 2)`` (the
object with marker 3 ends in the container with marker 2) or ``hand_over(3)``. Each object
slot holds one or more marker ids: one for a definite object ("the red cube"), several when
any one of them will do ("one of the blocks"); the planner picks the cheapest. Literals
naming positions (``at_position_of``, ``push_toward``) refer to where objects stood when the
plan starts (the marker map of ``all_update()``), and are carried out in the order given.

:func:`goal_json_schema` is the JSON schema an LLM fills instead of writing primitives;
:func:`goal_problems` checks a goal against an Environment before planning. An
:class:`Intent` is what a plan was made for (its Goal and what feedback taught); planners
that plan from goals attach it to the plans they return
(:attr:`leracs.planning.plan.TaskPlan.intent`), and a session stores it with the plan.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from leracs.errors import LeracsError
from leracs.robot.symbolic import capacity, is_graspable
from leracs.scene.entities import Entity
from leracs.scene.environment import Environment


class GoalError(LeracsError):
    """A goal that cannot be read or names objects the environment does not have."""


Direction = Literal["forward", "backward", "left", "right"]
#: Where push targets stood when a goal was first planned: marker id -> (x, y) in m, robot
#: base frame (a re-plan after someone moved a target keeps these spots).
Spots = Mapping[str, tuple[float, float]]
_CHOICE_DESCRIPTION = (
    'marker ids (strings such as "3"): one id for a definite object, several when any one of them will do'
)


def _choice(value: Any) -> Any:
    """Accept one id (``"3"`` or ``3``) or a list of ids; give a list of id strings."""
    items = value if isinstance(value, list | tuple) else [value]
    out: list[str] = []
    for item in items:
        if isinstance(item, bool) or not isinstance(item, str | int):
            raise ValueError(f'a marker id must be a string such as "3", got {item!r}')
        text = str(item).strip().strip('"')
        if not text.isdigit():
            raise ValueError(f'a marker id must be digits such as "3", got {item!r}')
        out.append(str(int(text)))
    if not out:
        raise ValueError("an object slot needs at least one marker id")
    return list(dict.fromkeys(out))


class _Literal(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")

    @model_validator(mode="before")
    @classmethod
    def _ids(cls, value: Any) -> Any:
        if isinstance(value, dict):
            return {k: _choice(v) if k in _ID_FIELDS else v for k, v in value.items()}
        return value

    def slots(self) -> dict[str, list[str]]:
        """The object slots of this literal, by field name."""
        return {name: getattr(self, name) for name in _ID_FIELDS if name in type(self).model_fields}

    def subject(self) -> list[str]:
        """The ids of what the literal is about: its object, or the holder a drawer literal opens."""
        slots = self.slots()
        return slots.get("object") or slots.get("holder") or []


_ID_FIELDS = ("object", "container", "support", "target", "holder")
Ids = Annotated[list[str], Field(min_length=1, description=_CHOICE_DESCRIPTION)]


class _ObjectLiteral(_Literal):
    """A literal about an object (one id, or several when any one of them will do)."""

    object: Ids


class HandOver(_ObjectLiteral):
    """The object is held out to the user at the hand-over pose (always the last action)."""

    type: Literal["hand_over"] = "hand_over"


class Hold(_ObjectLiteral):
    """The object is in the gripper when the plan ends (picked up, not handed over)."""

    type: Literal["hold"] = "hold"


class Inside(_ObjectLiteral):
    """The object stands inside the container (a case holds two, a fuse holder one)."""

    type: Literal["inside"] = "inside"
    container: Ids


class OnTop(_ObjectLiteral):
    """The object stands on top of the support object (a tower)."""

    type: Literal["on_top"] = "on_top"
    support: Ids


class OnTable(_ObjectLiteral):
    """The object stands on the table (there is no primitive that puts it back there)."""

    type: Literal["on_table"] = "on_table"


class AtPositionOf(_ObjectLiteral):
    """The object is pushed to where the target stood when the plan started.

    The target is moved out of the way first (into a case, onto another object, or pushed
    aside when it is itself pushed later); pushes move 5 cm each, so the object ends within
    2.5 cm of the spot along x and y.
    """

    type: Literal["at_position_of"] = "at_position_of"
    target: Ids


class Push(_ObjectLiteral):
    """The object is pushed 5 cm once per direction (robot base frame: forward = +x)."""

    type: Literal["push"] = "push"
    directions: list[Direction] = Field(min_length=1)


class PushToward(_ObjectLiteral):
    """The object is pushed *fraction* of the way towards where the target stood."""

    type: Literal["push_toward"] = "push_toward"
    target: Ids
    fraction: float = Field(gt=0.0, le=1.0)


class Beside(_ObjectLiteral):
    """The object is pushed to stand next to the target (on *side* of it: forward,
    backward, left or right in the robot base frame; any side when None), a few cm apart.

    Pushes move 5 cm each, so the gap between the two is 0.5 to 5.5 cm and the object
    ends within 2.5 cm of the target's centre line on that side.
    """

    type: Literal["beside"] = "beside"
    target: Ids
    side: Direction | None = None


class DrawerOpen(_Literal):
    """The fuse holder (a drawer) is open."""

    type: Literal["drawer_open"] = "drawer_open"
    holder: Ids


GoalLiteral = Annotated[
    HandOver | Hold | Inside | OnTop | OnTable | AtPositionOf | Push | PushToward | Beside | DrawerOpen,
    Field(discriminator="type"),
]
#: Literals the robot realises by pushing, in the goal's order.
PUSH_LITERALS = (AtPositionOf, Push, PushToward, Beside)
PushLiteral = AtPositionOf | Push | PushToward | Beside
#: Literals that end the plan with the object in the hand.
TERMINAL_LITERALS = (HandOver, Hold)


class Goal(BaseModel):
    """What must hold when the plan is done."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    literals: list[GoalLiteral] = Field(
        default_factory=list, description="conditions that must hold at the end, in order"
    )
    separate: list[list[str]] = Field(
        default_factory=list,
        description=(
            "groups of object marker ids: those of a group that the goal puts into containers "
            "must end in different containers, and those it stacks onto objects on different towers"
        ),
    )
    summary: str = Field(default="", description="the instruction in a few words")
    question: str = Field(default="", description="a question to the user when the instruction cannot be planned")

    @field_validator("separate", mode="before")
    @classmethod
    def _groups(cls, value: Any) -> Any:
        if isinstance(value, list):
            return [_choice(group) for group in value]
        return value

    def marker_ids(self) -> list[str]:
        """Every marker id the goal names, in order of first mention."""
        out: dict[str, None] = {}
        for literal in self.literals:
            for ids in literal.slots().values():
                out.update(dict.fromkeys(ids))
        for group in self.separate:
            out.update(dict.fromkeys(group))
        return list(out)


class Intent(BaseModel):
    """What a plan was made for: the Goal, the instruction it was read from, and what the
    user's feedback has taught so far, by marker id: what to move out of the way before
    picking an object (``pick_after``) or placing onto or into one (``place_after``), and
    the step sequences turned down (``avoid``). The thesis's plan JSON leaves it out."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    goal: Goal
    instruction: str = ""
    pick_after: dict[str, frozenset[str]] = Field(default_factory=dict)
    place_after: dict[str, frozenset[str]] = Field(default_factory=dict)
    avoid: frozenset[tuple[str, ...]] = frozenset()


def parse_goal(data: str | dict[str, Any]) -> Goal:
    """A Goal from JSON text or a decoded dictionary; a :class:`GoalError` names what is wrong."""
    try:
        if isinstance(data, str):
            return Goal.model_validate_json(data)
        return Goal.model_validate(data)
    except ValidationError as exc:
        first = exc.errors()[0]
        where = ".".join(str(p) for p in first.get("loc", ()))
        kinds = ", ".join(str(m.model_fields["type"].default) for m in _LITERAL_MODELS)
        raise GoalError(f"not a goal: {where}: {first.get('msg')} (literal types: {kinds})") from None


def goal_json_schema() -> dict[str, Any]:
    """The JSON schema of a :class:`Goal`, for an LLM's structured output (LLM+P)."""
    schema = Goal.model_json_schema()
    for model in _LITERAL_MODELS:
        definition = schema["$defs"][model.__name__]
        definition["required"] = ["type", *[k for k in definition.get("required", []) if k != "type"]]
    schema["description"] = (
        "The goal of an instruction over the environment's marker ids; the offline planner "
        "turns it into primitives. Literal types: " + ", ".join(_literal_docs())
    )
    return schema


_LITERAL_MODELS = (HandOver, Hold, Inside, OnTop, OnTable, AtPositionOf, Push, PushToward, Beside, DrawerOpen)


def goal_response_format() -> dict[str, Any]:
    """An OpenAI-style ``response_format`` asking for a Goal (non-strict: the schema has defaults)."""
    return {"type": "json_schema", "json_schema": {"name": "goal", "strict": False, "schema": goal_json_schema()}}


def _literal_docs() -> list[str]:
    out = []
    for model in _LITERAL_MODELS:
        doc = (model.__doc__ or "").strip().splitlines()[0]
        out.append(f"{model.model_fields['type'].default} ({doc})")
    return out


def without_markers(goal: Goal, gone: set[str] | frozenset[str]) -> tuple[Goal, list[str]]:
    """*goal* over what is left when the objects of *gone* are no longer on the table, and
    the literals that named only such an object (those can no longer be reached).

    A slot with alternatives ("one of the blocks", "a case") keeps the others; a literal
    whose slot had no other object is listed (in words) and left out of the goal returned.
    Separate groups lose the gone ids."""
    if not gone:
        return goal, []
    kept: list[Any] = []
    lost: list[str] = []
    for literal in goal.literals:
        slots = literal.slots()
        reduced = {name: [i for i in ids if i not in gone] for name, ids in slots.items()}
        empty = [name for name, ids in reduced.items() if not ids]
        if empty:
            named = ", ".join(f'marker "{i}"' for name in empty for i in slots[name])
            lost.append(f"{literal.type} names {named}")
            continue
        # An object on top of, or pushed to, or beside a different one: one object left
        # for both is no choice at all ("one of the blocks on the other" with one block).
        pair = [ids for name, ids in reduced.items() if name in ("object", "support", "target")]
        if len(pair) == 2 and len(pair[0]) == 1 and pair[0] == pair[1]:
            named = ", ".join(f'marker "{i}"' for i in sorted(set(slots["object"]) & gone))
            lost.append(f"{literal.type} needs two different objects and names {named}")
            continue
        kept.append(literal.model_copy(update=reduced) if reduced != slots else literal)
    groups = [[i for i in group if i not in gone] for group in goal.separate]
    update = {"literals": kept, "separate": [g for g in groups if len(g) > 1]}
    return goal.model_copy(update=update), lost


def goal_problems(goal: Goal, environment: Environment) -> list[str]:
    """Why *goal* cannot be planned in *environment* (unknown ids, wrong kinds); empty if fine."""
    problems: list[str] = []
    known = environment.marker_ids()
    for literal in goal.literals:
        for slot, ids in literal.slots().items():
            for marker_id in ids:
                entity = environment.by_marker(marker_id)
                if entity is None:
                    problems.append(f'{literal.type}: no object has marker "{marker_id}"; markers: {", ".join(known)}')
                    continue
                wrong = _slot_kind_problem(slot, entity)
                if slot == "target" and isinstance(literal, AtPositionOf) and not is_graspable(entity):
                    wrong = "does not move out of the way; I can only push to where a block or rectangle stands"
                if wrong:
                    problems.append(f"{literal.type}: {entity} {wrong}")
    for group in goal.separate:
        for marker_id in group:
            if environment.by_marker(marker_id) is None:
                problems.append(f'separate: no object has marker "{marker_id}"')
    return problems


def _slot_kind_problem(slot: str, entity: Entity) -> str | None:
    if slot in ("object", "support") and not is_graspable(entity):
        return "cannot be moved or stacked on; only blocks, rectangles and the dummy fuse can"
    if slot == "container" and capacity(entity) is None:
        return "is not a container; objects go into cases and fuse holders"
    if slot == "holder" and entity.kind != "fuse_holder":
        return "is not a fuse holder; only fuse holders open"
    return None

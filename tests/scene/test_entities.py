"""Entity names and states in the thesis notation."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from pydantic import BaseModel

from leracs.errors import LeracsError
from leracs.scene.entities import Entity, EntityNameError, State, StateKind

CUBE = Entity(name="red_cube", marker_id="3")


@pytest.mark.parametrize(
    "text",
    [
        '<red_cube(marker_id:"3")>',
        "<red_cube(marker_id:3)>",
        '<red_cube(marker_id:\\"3\\")>',  # the thesis's escaped quotes
        '<red_cube(marker_id:\\\\"3\\\\")>',  # ... escaped twice
        "<red_cube(marker_id:`3`)>",  # Fig. 17
        "<red_cube(marker_id:\\`3\\`)>",
        "<red_cube(marker_id:'3')>",
        "<red_cube(marker_id = 3)>",
        " < red_cube ( marker_id : 3 ) > ",
        "red_cube(marker_id:3)",  # no angle brackets
        "<Red-Cube(marker_id:3)>",
        "<red cube(marker_id:3)>",
    ],
)
def test_entity_variants_read_as_one_entity(text: str) -> None:
    assert Entity.parse(text) == CUBE


def test_entity_without_marker_and_its_text() -> None:
    table = Entity.parse("table")
    assert table == Entity(name="table")
    assert table.marker_id is None
    assert str(table) == "<table>"
    assert str(CUBE) == '<red_cube(marker_id:"3")>'


@pytest.mark.parametrize(
    "text", ["", "<>", "<3cube>", "<red_cube(marker_id:)>", "<red_cube(id:3)>", "<a>>"]
)
def test_not_an_entity_is_a_one_line_leracs_error(text: str) -> None:
    with pytest.raises(EntityNameError) as exc:
        Entity.parse(text)
    assert isinstance(exc.value, LeracsError)
    message = str(exc.value)
    assert "\n" not in message
    assert 'expected <name> or <name(marker_id:"N")>' in message


def test_colour_and_kind() -> None:
    assert (CUBE.colour, CUBE.kind) == ("red", "cube")
    rect = Entity(name="yellow_rectangle", marker_id="5")
    assert (rect.colour, rect.kind) == ("yellow", "rectangle")
    holder = Entity(name="fuse_holder", marker_id="0")
    assert (holder.colour, holder.kind) == (None, "fuse_holder")


def test_entities_sort_hash_and_compare_by_name_then_marker() -> None:
    names = [
        Entity(name="red_cube", marker_id="3"),
        Entity(name="blue_cube", marker_id="4"),
        Entity(name="blue_cube"),
        Entity(name="blue_case", marker_id="1"),
    ]
    assert [str(e) for e in sorted(names)] == [
        '<blue_case(marker_id:"1")>',
        "<blue_cube>",
        '<blue_cube(marker_id:"4")>',
        '<red_cube(marker_id:"3")>',
    ]
    assert len({CUBE, Entity.parse("<red_cube(marker_id:3)>"), Entity(name="red_cube")}) == 2
    assert Entity(name="red_cube", marker_id="4") != CUBE


class _Holder(BaseModel):
    entity: Entity
    state: State


def test_entity_and_state_are_strings_on_the_wire() -> None:
    held = _Holder.model_validate({"entity": "red_cube(marker_id:3)", "state": "inside_hand()"})
    assert held.entity == CUBE and held.state == State.held()
    assert held.model_dump() == {"entity": '<red_cube(marker_id:"3")>', "state": "inside_hand()"}
    assert _Holder.model_validate_json(held.model_dump_json()) == held


@pytest.mark.parametrize(
    ("text", "kind", "target"),
    [
        ("on_something(<table>)", StateKind.ON_SOMETHING, Entity(name="table")),
        ("on_something(table)", StateKind.ON_SOMETHING, Entity(name="table")),
        (
            'inside_something(<red_case(marker_id:"2")>)',
            StateKind.INSIDE_SOMETHING,
            Entity(name="red_case", marker_id="2"),
        ),
        (
            "on_something(<yellow_rectangle(marker_id:`5`)>)",
            StateKind.ON_SOMETHING,
            Entity(name="yellow_rectangle", marker_id="5"),
        ),
        ("inside_hand()", StateKind.INSIDE_HAND, None),
        (" open( ) ", StateKind.OPEN, None),
        ("closed()", StateKind.CLOSED, None),
    ],
)
def test_states_of_the_state_list(text: str, kind: StateKind, target: Entity | None) -> None:
    state = State.parse(text)
    assert (state.kind, state.target) == (kind, target)
    assert State.parse(str(state)) == state


@pytest.mark.parametrize(
    ("text", "fragment"),
    [
        (
            "crush()",
            "unknown state crush(); allowed: on_something(), inside_something(), inside_hand()",
        ),
        ("inside_hand", "not a state"),
        ("On_something(<table>)", "not a state"),
        ("on_something()", "on_something() needs an entity"),
        ("inside_something()", "inside_something() needs an entity"),
        ("inside_hand(<table>)", "inside_hand() takes no entity"),
        ("open(<fuse_holder>)", "open() takes no entity"),
        ("on_something(<3>)", "not an entity name"),
    ],
)
def test_bad_states_are_one_line_errors(text: str, fragment: str) -> None:
    with pytest.raises(EntityNameError) as exc:
        State.parse(text)
    assert fragment in str(exc.value)
    assert "\n" not in str(exc.value)


def test_state_constructors_and_text() -> None:
    case = Entity(name="blue_case", marker_id="1")
    assert str(State.on(case)) == 'on_something(<blue_case(marker_id:"1")>)'
    assert str(State.inside(case)) == 'inside_something(<blue_case(marker_id:"1")>)'
    assert str(State.held()) == "inside_hand()"
    assert StateKind.ON_SOMETHING.takes_target and not StateKind.OPEN.takes_target


_names = st.from_regex(r"[a-z][a-z0-9]{0,6}(_[a-z0-9]{1,6}){0,2}", fullmatch=True)
_markers = st.none() | st.from_regex(r"[A-Za-z0-9]{1,3}", fullmatch=True)


@settings(max_examples=60, deadline=None)
@given(name=_names, marker=_markers, kind=st.sampled_from(list(StateKind)))
def test_entity_and_state_text_round_trip(name: str, marker: str | None, kind: StateKind) -> None:
    entity = Entity(name=name, marker_id=marker)
    assert Entity.parse(str(entity)) == entity
    state = State(kind=kind, target=entity if kind.takes_target else None)
    assert State.parse(str(state)) == state

"""Scenarios of thesis Tables 2-3 (+ App. 9) and their goal predicates on hand-made outcomes."""

from __future__ import annotations

import pytest

from leracs.errors import UsageError
from leracs.experiments.scenarios import (
    AllOf,
    DrawerOpen,
    HandedOver,
    InPlaceOf,
    Inside,
    Position,
    Selector,
    SeparateContainers,
    SortedByColour,
    Tower,
    WorldOutcome,
    load_scenarios,
    scenario,
    scenarios,
)
from leracs.scene.entities import Entity, State, StateKind
from leracs.scene.environment import table_environment

RED = Entity(name="red_cube", marker_id="3")
BLUE = Entity(name="blue_cube", marker_id="4")
YELLOW = Entity(name="yellow_rectangle", marker_id="5")
GREEN = Entity(name="green_rectangle", marker_id="0")
RED_CASE = Entity(name="red_case", marker_id="2")
BLUE_CASE = Entity(name="blue_case", marker_id="1")
OBJECTS = [RED, BLUE, YELLOW, GREEN, RED_CASE, BLUE_CASE]
START: dict[str, Position] = {
    "3": (0.40, 0.20, 0.045),
    "4": (0.40, -0.20, 0.045),
    "5": (0.42, 0.06, 0.09),
    "0": (0.42, -0.07, 0.09),
    "2": (0.60, 0.17, 0.006),
    "1": (0.60, -0.17, 0.006),
}


def outcome(
    states: dict[Entity, State] | None = None, moved: dict[str, Position] | None = None, handed: str | None = None
) -> WorldOutcome:
    """Objects in *states* (the rest on the table), at START moved by *moved*."""
    return WorldOutcome(
        environment=table_environment(OBJECTS, states or {}),
        positions_m={**START, **(moved or {})},
        initial_positions_m=START,
        handed=handed,
    )


def in_case(*pairs: tuple[Entity, Entity]) -> WorldOutcome:
    states = {item: State.inside(box) for item, box in pairs}
    moved = {
        item.marker_id or "": (START[box.marker_id or ""][0], START[box.marker_id or ""][1], 0.05)
        for item, box in pairs
    }
    return outcome(states, moved)


CUBE, RECT, CASE = Selector(kinds=["cube"]), Selector(kinds=["rectangle"]), Selector(kinds=["case"])


def test_the_tables_are_all_there() -> None:
    rows = load_scenarios()
    assert [r.key for r in rows] == [f"simple/{n}" for n in range(1, 11)] + [f"complex/{n}" for n in range(1, 11)] + [
        "fuse_rack/1"
    ]
    tabled = [r for r in rows if r.setting != "fuse_rack"]
    assert [r.task_type for r in tabled[:10]] == list("abcdeabcde")
    assert {r.specificity for r in tabled if r.number <= 5} == {"general"}
    assert {r.specificity for r in tabled if r.number > 5} == {"scene_specific"}
    assert scenario("complex", 10).textual_instruction == (
        "Sort the blocks in the cases by color and the rectangles in each a separate case."
    )
    differing = [r.key for r in rows if r.textual_goal != r.goal]
    assert differing == ["simple/7"]
    with pytest.raises(UsageError, match="scenarios: 1, 2"):
        scenario("simple", 11)
    with pytest.raises(UsageError, match="settings"):
        scenarios("kitchen")


def test_simple_7_textual_and_goal_instruction_disagree() -> None:
    row = scenario("simple", 7)
    blue_in_red, blue_in_blue = in_case((BLUE, RED_CASE)), in_case((BLUE, BLUE_CASE))
    assert row.textual_goal.check(blue_in_red).ok and not row.textual_goal.check(blue_in_blue).ok
    assert row.goal.check(blue_in_blue).ok and not row.goal.check(blue_in_red).ok


def test_handed_over() -> None:
    held = outcome({RED: State.held()}, handed="3")
    assert HandedOver(object=CUBE).check(held).ok
    assert HandedOver(object=Selector(kinds=["cube"], colour="red")).check(held).ok
    assert not HandedOver(object=Selector(kinds=["cube"], colour="blue")).check(held).ok
    assert not HandedOver(object=RECT).check(held).ok
    assert not HandedOver(object=CUBE).check(outcome({RED: State.held()})).ok  # held, not handed over


def test_inside_any_and_all() -> None:
    one = in_case((RED, BLUE_CASE))
    assert Inside(object=CUBE, container=CASE, quantifier="any").check(one).ok
    assert not Inside(object=CUBE, container=CASE).check(one).ok
    assert Inside(object=CUBE, container=CASE).check(in_case((RED, BLUE_CASE), (BLUE, BLUE_CASE))).ok
    assert not Inside(object=CUBE, container=CASE, quantifier="any").check(outcome()).ok
    # the state says inside, but the block lies 20 cm away from the case: not inside
    slipped = outcome({RED: State.inside(BLUE_CASE)})
    assert not Inside(object=Selector(kinds=["cube"], colour="red"), container=CASE).check(slipped).ok
    # the thesis writes on_something(<case>) for a block in a case
    on_case = outcome({RED: State.on(RED_CASE)}, {"3": (0.60, 0.17, 0.05)})
    assert Inside(object=Selector(kinds=["cube"], colour="red"), container=CASE).check(on_case).ok


def test_tower() -> None:
    tower = outcome({BLUE: State.on(RED)}, {"4": (0.401, 0.199, 0.09)})
    assert Tower(top=CUBE, bottom=CUBE).check(tower).ok
    assert (
        Tower(top=Selector(kinds=["cube"], colour="blue"), bottom=Selector(kinds=["cube"], colour="red"))
        .check(tower)
        .ok
    )
    assert not Tower(top=Selector(kinds=["cube"], colour="red"), bottom=CUBE).check(tower).ok
    fallen = outcome({BLUE: State.on(RED)}, {"4": (0.46, 0.20, 0.045)})
    assert not Tower(top=CUBE, bottom=CUBE).check(fallen).ok
    assert not Tower(top=CUBE, bottom=CUBE).check(outcome()).ok


def test_in_place_of() -> None:
    red_on_blue_spot = outcome({BLUE: State.inside(BLUE_CASE)}, {"3": (0.42, -0.18, 0.045), "4": (0.60, -0.17, 0.05)})
    assert InPlaceOf(object=CUBE, target=CUBE).check(red_on_blue_spot).ok
    red, blue = Selector(kinds=["cube"], colour="red"), Selector(kinds=["cube"], colour="blue")
    assert InPlaceOf(object=red, target=blue).check(red_on_blue_spot).ok
    assert not InPlaceOf(object=blue, target=red).check(red_on_blue_spot).ok
    short = outcome(moved={"3": (0.40, -0.14, 0.045)})
    verdict = InPlaceOf(object=red, target=blue).check(short)
    assert not verdict.ok and "6.0 cm" in verdict.reason
    assert not InPlaceOf(object=CUBE, target=CUBE).check(outcome()).ok  # nothing moved: not the other's place
    lifted = outcome({RED: State.on(YELLOW)}, {"3": (0.40, -0.20, 0.14)})
    assert not InPlaceOf(object=red, target=blue).check(lifted).ok  # not standing on the table


def test_a_push_goal_is_out_of_reach_when_its_objects_do_not_start_on_the_table() -> None:
    red, blue = Selector(kinds=["cube"], colour="red"), Selector(kinds=["cube"], colour="blue")
    start = table_environment(OBJECTS, {})
    assert InPlaceOf(object=CUBE, target=CUBE).unreachable(start) == ""
    blue_in_case = table_environment(OBJECTS, {BLUE: State.inside(BLUE_CASE)})
    assert InPlaceOf(object=red, target=blue).unreachable(blue_in_case)  # its spot is inside a case
    assert InPlaceOf(object=blue, target=red).unreachable(blue_in_case)  # it cannot be pushed
    assert "cube" in InPlaceOf(object=CUBE, target=CUBE).unreachable(blue_in_case)
    assert InPlaceOf(object=CUBE, target=RECT).unreachable(blue_in_case) == ""  # red may go where one stood
    both = AllOf(parts=[Inside(object=RECT, container=CASE), InPlaceOf(object=red, target=blue)])
    assert both.unreachable(blue_in_case) and not both.unreachable(start)


def test_sorted_by_colour() -> None:
    both = in_case((RED, RED_CASE), (BLUE, BLUE_CASE))
    everything = Selector(kinds=["cube", "rectangle"])
    assert SortedByColour(object=everything, container=CASE).check(both).ok
    swapped = in_case((RED, BLUE_CASE), (BLUE, RED_CASE))
    assert not SortedByColour(object=everything, container=CASE).check(swapped).ok
    extra = in_case((RED, RED_CASE), (BLUE, BLUE_CASE), (YELLOW, RED_CASE))
    assert not SortedByColour(object=everything, container=CASE, only=True).check(extra).ok
    assert SortedByColour(object=CUBE, container=CASE, only=False).check(extra).ok
    assert SortedByColour(object=everything, container=CASE).check(extra).ok  # the thesis's goal: only those
    assert not SortedByColour(object=RECT, container=CASE).check(extra).ok  # no rectangle has a case colour
    # Scenario 5 of both tables is that goal: the blocks of no case's colour are free.
    for setting in ("simple", "complex"):
        row = scenario(setting, 5)
        assert isinstance(row.goal, SortedByColour) and isinstance(row.textual_goal, SortedByColour)
        assert not row.goal.only and not row.textual_goal.only


def test_separate_containers() -> None:
    apart = in_case((YELLOW, RED_CASE), (GREEN, BLUE_CASE))
    assert SeparateContainers(object=RECT, container=CASE).check(apart).ok
    together = in_case((YELLOW, BLUE_CASE), (GREEN, BLUE_CASE))
    assert not SeparateContainers(object=RECT, container=CASE).check(together).ok
    assert not SeparateContainers(object=RECT, container=CASE).check(in_case((YELLOW, RED_CASE))).ok


def test_complex_10_needs_both_parts() -> None:
    goal = scenario("complex", 10).textual_goal
    assert isinstance(goal, AllOf)
    assert goal.check(in_case((RED, RED_CASE), (BLUE, BLUE_CASE), (YELLOW, RED_CASE), (GREEN, BLUE_CASE))).ok
    assert not goal.check(in_case((RED, RED_CASE), (BLUE, BLUE_CASE), (YELLOW, RED_CASE), (GREEN, RED_CASE))).ok
    assert not goal.check(in_case((RED, BLUE_CASE), (BLUE, RED_CASE), (YELLOW, RED_CASE), (GREEN, BLUE_CASE))).ok


def test_fuse_rack_case() -> None:
    holder_0, holder_4 = Entity(name="fuse_holder", marker_id="0"), Entity(name="fuse_holder", marker_id="4")
    fuse = Entity(name="dummy_fuse", marker_id="2")
    opened = State(kind=StateKind.OPEN)

    def rack(states: dict[Entity, State]) -> WorldOutcome:
        return WorldOutcome(environment=table_environment([holder_0, holder_4, fuse], states))

    goal = scenario("fuse_rack", 1).goal
    assert goal.check(rack({holder_0: opened, holder_4: opened, fuse: State.inside(holder_0)})).ok
    assert not goal.check(rack({holder_0: opened, holder_4: opened, fuse: State.inside(holder_4)})).ok
    assert not goal.check(
        rack({holder_0: opened, holder_4: State(kind=StateKind.CLOSED), fuse: State.inside(holder_0)})
    ).ok
    assert DrawerOpen(holder=Selector(kinds=["fuse_holder"], marker_id="0")).check(rack({holder_0: opened})).ok

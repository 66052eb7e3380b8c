"""The PDDL domain through unified-planning + pyperplan, on small hand-made states."""

from __future__ import annotations

import pytest

from leracs.planning.offline import pddl
from leracs.planning.offline.pddl import Atom, Step, scope_for, solve
from leracs.planning.offline.synthetic import synthetic_layout
from leracs.scene.entities import Entity, State, StateKind
from leracs.scene.environment import table_environment

RED = Entity(name="red_cube", marker_id="3")
BLUE = Entity(name="blue_cube", marker_id="4")
GREEN = Entity(name="green_cube", marker_id="6")
RED_CASE = Entity(name="red_case", marker_id="2")
BLUE_CASE = Entity(name="blue_case", marker_id="1")
OBJECTS = [RED, BLUE, GREEN, RED_CASE, BLUE_CASE]


def plan(states: dict[Entity, State], goals: list[Atom]) -> list[Step] | None:
    env = table_environment(OBJECTS, states)
    return solve(env, goals, scope_for(env, [m for a in goals for m in a.args]))


def test_pick_and_place_into_a_case() -> None:
    assert plan({}, [Atom("inside", ("3", "2"))]) == [Step("pick", ("3",)), Step("place", ("3", "2"))]


def test_a_blocker_on_top_is_moved_first() -> None:
    steps = plan({BLUE: State.on(RED)}, [Atom("handed", ("3",))])
    assert steps is not None
    assert steps[0] == Step("pick", ("4",)) and steps[1].name == "place"
    assert steps[-2:] == [Step("pick", ("3",)), Step("hand_over", ("3",))]


def test_a_full_case_is_emptied_to_make_room() -> None:
    full = {BLUE: State.inside(RED_CASE), GREEN: State.inside(RED_CASE)}
    steps = plan(full, [Atom("inside", ("3", "2"))])
    assert steps is not None
    assert steps[0].name == "pick" and steps[0].args[0] in ("4", "6")
    assert steps[-1] == Step("place", ("3", "2"))


def test_the_hand_over_is_the_last_action() -> None:
    steps = plan({}, [Atom("handed", ("3",)), Atom("inside", ("4", "1"))])
    assert steps is not None and steps[-1] == Step("hand_over", ("3",))


def test_impossible_goals_give_none() -> None:
    assert plan({}, [Atom("on", ("3", "4")), Atom("on", ("4", "3"))]) is None
    assert plan({RED: State.inside(RED_CASE)}, [Atom("on_table", ("3",))]) is None
    assert plan({}, [Atom("handed", ("3",)), Atom("handed", ("4",))]) is None


def test_a_fuse_holder_must_be_opened_first() -> None:
    holder = Entity(name="fuse_holder", marker_id="0")
    fuse = Entity(name="dummy_fuse", marker_id="2")
    env = table_environment([holder, fuse], {holder: State(kind=StateKind.CLOSED)})
    steps = solve(env, [Atom("inside", ("2", "0"))], scope_for(env, ["2", "0"]))
    assert steps == [Step("opendrawer", ("0",)), Step("pick", ("2",)), Step("place", ("2", "0"))]


def test_the_scope_of_a_large_scene_is_what_the_goal_involves() -> None:
    layout = synthetic_layout(24)
    env = table_environment([s.entity for s in layout.objects])
    scope = scope_for(env, ["5", "0"])
    assert scope.items == ["5"]
    assert "0" in scope.containers and len(scope.containers) == 4  # the goal's case plus spare room
    assert scope_for(env, ["5", "0"], spare_containers=False).containers == ["0"]


def test_unknown_atoms_are_refused() -> None:
    env = table_environment(OBJECTS)
    with pytest.raises(pddl.SymbolicPlanningError, match="unknown goal atom"):
        solve(env, [Atom("crushed", ("3",))], scope_for(env, ["3"]))

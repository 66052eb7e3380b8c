"""The PDDL domain through unified-planning + pyperplan, on small hand-made states."""

from __future__ import annotations

import pytest

from leracs.planning.symbolic import pddl
from leracs.planning.symbolic.pddl import Atom, Step, scope_for, solve
from leracs.planning.symbolic.synthetic import synthetic_layout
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


def test_constraints_order_picks_and_places_and_keep_objects_out_of_cases() -> None:
    env = table_environment(OBJECTS)
    goal = [Atom("inside", ("3", "2")), Atom("inside", ("4", "1"))]
    ids = ["3", "2", "4", "1"]
    # Marker 3 only after marker 4 has moved (a tall neighbour in the hand's way).
    after = pddl.Constraints(pick={"3": frozenset({"4"})})
    steps = solve(env, goal, scope_for(env, ids), after)
    assert steps is not None
    picks = [s.args[0] for s in steps if s.name == "pick"]
    assert picks.index("4") < picks.index("3")
    # Nothing goes into the red case before marker 4 has moved.
    steps = solve(env, goal, scope_for(env, ids), pddl.Constraints(place={"2": frozenset({"4"})}))
    assert steps is not None and picks_before(steps, "2") >= {"4"}
    # What was picked earlier in the plan counts as moved.
    red_only, ids = [Atom("inside", ("3", "2"))], ["3", "2", "6"]
    green_first = solve(env, red_only, scope_for(env, ids), pddl.Constraints(pick={"3": frozenset({"6"})}))
    assert green_first is not None and green_first[0] == Step("pick", ("6",)) and len(green_first) == 4
    moved = pddl.Constraints(pick={"3": frozenset({"6"})}, moved=frozenset({"6"}))
    assert solve(env, red_only, scope_for(env, ids), moved) == [Step("pick", ("3",)), Step("place", ("3", "2"))]
    # Green must move before red is picked, but may not go into a case: onto blue it goes.
    only = pddl.Constraints(pick={"3": frozenset({"6"})}, stack_only=frozenset({"6"}))
    steps = solve(env, [Atom("inside", ("3", "2"))], scope_for(env, ["3", "2", "6", "4"]), only)
    assert steps is not None and Step("place", ("6", "4")) in steps


def picks_before(steps: list[Step], container: str) -> set[str]:
    """The objects picked before the first placing into *container*."""
    first = next(i for i, s in enumerate(steps) if s.name == "place" and s.args[1] == container)
    return {s.args[0] for s in steps[:first] if s.name == "pick"}


def test_hidden_containers_are_no_spare_room() -> None:
    env = table_environment(OBJECTS)
    assert "1" not in scope_for(env, ["3", "2"], hidden=frozenset({"1"})).containers
    assert "1" in scope_for(env, ["3", "2"]).containers

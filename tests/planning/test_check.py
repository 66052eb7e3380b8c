"""The plan checker: planted faults (table-driven and random), the thesis's own plans."""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from leracs.planning.check import IssueKind, PlanCheckError, check_plan
from leracs.planning.plan import TaskCohesion, TaskPlan, parse_task_plan
from leracs.robot.calls import Call
from leracs.robot.primitives import REGISTRY
from leracs.robot.registry import PrimitiveRegistry
from leracs.robot.symbolic import SymbolicState
from leracs.scene.entities import Entity, State, StateKind
from leracs.scene.environment import Environment, table_environment
from tests.planning.conftest import setting_environment, thesis

COMPLEX = setting_environment("complex")
MARKERS = COMPLEX.marker_ids()
HEAD = ["all_update()", "init_constraints()"]
PICK_PLACE = [*HEAD, 'move_to_marker("3")', 'grasp("open")', 'pick("3")', 'move_to_marker("2")', 'place("2")']


def make_plan(steps: list[str], before: Environment = COMPLEX, after: Environment | None = None) -> TaskPlan:
    return TaskPlan(
        task_cohesion=TaskCohesion(task_sequence=steps, step_instructions=[f"do {s}" for s in steps], object_name=[]),
        environment_before=before,
        environment_after=after if after is not None else before,
        instruction_summary="test",
    )


def without(environment: Environment, name: str, *, keep_in_objects: bool = False) -> Environment:
    objects = environment.objects if keep_in_objects else [o for o in environment.objects if str(o) != name]
    states = {k: v for k, v in environment.object_states.items() if k != name}
    return Environment(
        assets=environment.assets, asset_states=environment.asset_states, objects=objects, object_states=states
    )


# ---- table-driven: every fault class ------------------------------------------------------
@pytest.mark.parametrize(
    ("steps", "kind", "step", "fragment"),
    [
        (
            [*HEAD, 'move_to_marker("3")', 'crush("3")'],
            IssueKind.UNKNOWN_PRIMITIVE,
            4,
            "unknown primitive crush(); the known ones are all_update(), init_constraints()",
        ),
        (
            [*HEAD, 'move_to_marker("9")'],
            IssueKind.UNKNOWN_MARKER,
            3,
            'unknown marker "9"; the environment has markers "0", "1"',
        ),
        ([*HEAD, 'push("3", "up")'], IssueKind.BAD_ARGUMENT, 3, "unknown direction 'up'"),
        ([*HEAD, 'pick("3", "4")'], IssueKind.BAD_ARGUMENT, 3, "takes 1 argument, got 2"),
        ([*HEAD, 'grasp("half")'], IssueKind.BAD_ARGUMENT, 3, "must be one of open, close"),
        ([*HEAD, "pick 3"], IssueKind.SYNTAX, 3, "expected name(arguments)"),
        ([*PICK_PLACE[:5], 'move_to_marker("4")', 'pick("4")'], IssueKind.PRECONDITION, 7, "pick while holding"),
        ([*HEAD, 'move_to_marker("2")', 'place("2")'], IssueKind.PRECONDITION, 4, "holds nothing"),
        ([*PICK_PLACE[:5], 'grasp("close")'], IssueKind.PRECONDITION, 6, "two grasps in a row"),
        ([*PICK_PLACE[:5], 'pick("3")'], IssueKind.PRECONDITION, 6, "two grasps in a row"),
        ([*HEAD, 'pick("3")'], IssueKind.PRECONDITION, 3, 'move_to_marker("3") first'),
        (PICK_PLACE[2:], IssueKind.SETUP, None, "must start with all_update(), init_constraints()"),
        (
            ["init_constraints()", "all_update()", *PICK_PLACE[2:]],
            IssueKind.SETUP,
            None,
            "starts with init_constraints(), all_update()",
        ),
        ([], IssueKind.EMPTY, None, "no steps"),
    ],
)
def test_planted_fault_is_caught(steps: list[str], kind: IssueKind, step: int | None, fragment: str) -> None:
    result = check_plan(make_plan(steps), COMPLEX, REGISTRY, MARKERS)
    assert not result.ok
    matching = [i for i in result.issues if i.kind is kind]
    assert matching, result.issues
    assert matching[0].step == step
    assert fragment in str(matching[0]), str(matching[0])
    assert "\n" not in matching[0].message


def test_marker_missing_from_the_marker_map_is_caught() -> None:
    result = check_plan(make_plan(PICK_PLACE), COMPLEX, REGISTRY, markers=["0", "1", "2", "4", "5"])
    issues = [i for i in result.issues if i.kind is IssueKind.UNKNOWN_MARKER]
    assert [i.step for i in issues] == [3, 5]
    assert "not in the robot's marker map" in issues[0].message


@pytest.mark.parametrize("keep_in_objects", [False, True])
def test_object_lost_track_of_is_caught(keep_in_objects: bool) -> None:
    after = check_plan(make_plan(PICK_PLACE), COMPLEX).predicted_after
    lost = without(after, '<green_rectangle(marker_id:"0")>', keep_in_objects=keep_in_objects)
    result = check_plan(make_plan(PICK_PLACE, after=lost), COMPLEX, REGISTRY, MARKERS)
    assert [i.kind for i in result.issues] == [IssueKind.LOST_OBJECT]
    where = "object_states" if keep_in_objects else "objects"
    assert f'lost track of <green_rectangle(marker_id:"0")> (not in its {where})' in result.issues[0].message


def test_step_instruction_count_is_checked_for_plans_built_without_validation() -> None:
    plan = make_plan(PICK_PLACE)
    cohesion = TaskCohesion.model_construct(task_sequence=PICK_PLACE, step_instructions=["one"], object_name=[])
    broken = plan.model_copy(update={"task_cohesion": cohesion})
    result = check_plan(broken, COMPLEX)
    assert IssueKind.STEP_INSTRUCTIONS in result.kinds
    assert "7 actions but 1 step instructions" in result.problem_text()


def test_a_plan_starting_on_a_bad_step_is_still_checked_to_the_end() -> None:
    steps = [*HEAD, 'crush("3")', 'move_to_marker("2")', 'place("2")', 'move_to_marker("9")']
    kinds = [i.kind for i in check_plan(make_plan(steps), COMPLEX).issues]
    assert kinds == [IssueKind.UNKNOWN_PRIMITIVE, IssueKind.PRECONDITION, IssueKind.UNKNOWN_MARKER]


def test_a_newly_registered_primitive_is_known_to_the_checker() -> None:
    registry = PrimitiveRegistry()
    for primitive in REGISTRY:
        registry.register(
            primitive.name,
            args=primitive.args,
            description=primitive.description,
            preconditions=primitive.preconditions,
            effects=primitive.effects,
        )(primitive.run)
    registry.register("wave", description="Wave at the user.")(lambda ctx, call: None)
    steps = [*HEAD, "wave()"]
    assert IssueKind.UNKNOWN_PRIMITIVE in check_plan(make_plan(steps), COMPLEX).kinds
    assert check_plan(make_plan(steps), COMPLEX, registry).ok


# ---- the prediction and the model's environment_after ---------------------------------
def test_prediction_is_used_and_differences_are_shown_not_rejected() -> None:
    plan = make_plan(PICK_PLACE)  # the model claims nothing changes
    result = check_plan(plan, COMPLEX, REGISTRY, MARKERS)
    assert result.ok
    assert result.differences == (
        '<red_cube(marker_id:"3")>: the plan says on_something(<table>), the checker predicts '
        'inside_something(<red_case(marker_id:"2")>)',
    )
    checked = result.checked_plan(plan)
    assert (
        str(checked.environment_after.state_of('<red_cube(marker_id:"3")>'))
        == 'inside_something(<red_case(marker_id:"2")>)'
    )
    assert "the prediction is used" in result.report()


def test_on_a_case_counts_as_inside_it() -> None:
    red_cube, red_case = COMPLEX.by_marker("3"), COMPLEX.by_marker("2")
    assert red_cube is not None and red_case is not None
    says_on = COMPLEX.with_states({red_cube: State.on(red_case)})
    assert check_plan(make_plan(PICK_PLACE, after=says_on), COMPLEX).differences == ()


def test_a_failed_check_never_gives_a_checked_plan() -> None:
    plan = make_plan([*HEAD, 'crush("3")'])
    result = check_plan(plan, COMPLEX)
    with pytest.raises(PlanCheckError, match="unknown primitive crush"):
        result.checked_plan(plan)


def test_environment_before_differences_are_shown() -> None:
    other = without(COMPLEX, '<blue_cube(marker_id:"4")>')
    result = check_plan(make_plan(PICK_PLACE, before=other, after=COMPLEX), COMPLEX)
    assert result.ok
    assert result.before_differences == ()  # the model left an object out: nothing contradicts
    wrong = COMPLEX.with_states({Entity(name="blue_cube", marker_id="4"): State.held()})
    result = check_plan(make_plan(PICK_PLACE, before=wrong), COMPLEX)
    assert result.before_differences == (
        '<blue_cube(marker_id:"4")>: environment_before says inside_hand(), the scene has on_something(<table>)',
    )


# ---- the thesis's own plans ---------------------------------------------------------------
def test_thesis_example_3_and_fig17_towers_pass() -> None:
    env = Environment.loads(thesis("app6_1_3_example3_input.txt"))
    result = check_plan(parse_task_plan(thesis("app6_1_3_example3_output.txt")), env, REGISTRY, env.marker_ids())
    assert result.ok and result.differences == ()
    env = Environment.loads(thesis("fig17_environment.txt"))
    result = check_plan(parse_task_plan(thesis("fig17_plan.txt")), env, REGISTRY, env.marker_ids())
    assert result.ok, result.issues
    assert (
        str(result.predicted_after.state_of('<red_cube(marker_id:"3")>'))
        == 'on_something(<yellow_rectangle(marker_id:"5")>)'
    )


def test_thesis_example_2_passes_with_its_inside_hand_slip_shown() -> None:
    env = Environment.loads(thesis("app6_1_3_example2_input.txt"))
    result = check_plan(parse_task_plan(thesis("app6_1_3_example2_output.txt")), env)
    assert result.ok
    assert result.differences == (
        '<red_cube(marker_id:"1")>: the plan says inside_hand(), the checker predicts on_something(<table>)',
    )


def test_thesis_example_1_slip_is_caught() -> None:
    env = Environment.loads(thesis("app6_1_3_example1_input.txt"))
    result = check_plan(parse_task_plan(thesis("app6_1_3_example1_output.txt")), env)
    assert [(i.kind, i.step) for i in result.issues] == [(IssueKind.UNKNOWN_MARKER, 5), (IssueKind.PRECONDITION, 7)]


def test_thesis_app9_fuse_rack_sequence_passes_on_the_fuse_rack() -> None:
    rail, bars = Entity(name="fuse_rail"), Entity(name="bus_bars")
    holders = [Entity(name="fuse_holder", marker_id=m) for m in ("0", "4")]
    fuse = Entity(name="dummy_fuse", marker_id="2")
    env = table_environment(
        [rail, bars, *holders, fuse],
        {bars: State.on(rail), holders[0]: State(kind=StateKind.CLOSED), holders[1]: State(kind=StateKind.CLOSED)},
    )
    # App. 9 prints only the task sequence (no step instructions): read its steps.
    lines = thesis("app9_task_decomposition.txt").splitlines()
    sequence = [line.strip().strip('",').replace('\\"', '"') for line in lines if "(" in line]
    assert sequence[:2] == HEAD and len(sequence) == 13
    result = check_plan(make_plan(sequence, before=env), env, REGISTRY, ["0", "2", "4"])
    assert result.ok, result.issues
    assert str(result.predicted_after.state_of(fuse)) == 'inside_something(<fuse_holder(marker_id:"0")>)'
    closed_first = [s for s in sequence if "opendrawer" not in s]
    assert any("is closed" in i.message for i in check_plan(make_plan(closed_first, before=env), env).issues)


# ---- property tests: random valid plans, then one planted fault --------------------------
def _candidates(state: SymbolicState) -> dict[str, list[Call]]:
    markers = state.known_markers()
    groups = {
        "move": [Call("move_to_marker", (m,)) for m in markers],
        "pick": [Call("pick", (m,)) for m in markers],
        "place": [Call("place", (m,)) for m in markers],
        "push": [Call("push", (m, (d,))) for m in markers for d in ("left", "right", "forward", "backward")],
        "grasp": [Call("grasp", ("open",)), Call("grasp", ("close",))],
        "other": [Call("move_camera_state_low"), Call("hand_over")],
    }
    valid = {k: [c for c in calls if not REGISTRY.get(c.name).preconditions(state, c)] for k, calls in groups.items()}
    return {k: v for k, v in valid.items() if v}


@st.composite
def valid_plans(draw: st.DrawFn, max_steps: int = 18) -> tuple[list[str], Environment]:
    state = SymbolicState.start(COMPLEX)
    calls = [Call("all_update"), Call("init_constraints")]
    for call in calls:
        REGISTRY.get(call.name).effects(state, call)
        state.previous = call.name
    for _ in range(draw(st.integers(1, max_steps))):
        groups = _candidates(state)
        group = draw(st.sampled_from(sorted(groups)))
        call = draw(st.sampled_from(groups[group]))
        REGISTRY.get(call.name).effects(state, call)
        state.previous = "grasp_close" if call == Call("grasp", ("close",)) else call.name
        calls.append(call)
    return [str(c) for c in calls], state.environment_now()


FAST = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@FAST
@given(valid_plans())
def test_random_valid_plans_pass_with_the_walk_s_prediction(case: tuple[list[str], Environment]) -> None:
    steps, after = case
    result = check_plan(make_plan(steps, after=after), COMPLEX, REGISTRY, MARKERS)
    assert result.ok, result.issues
    assert result.predicted_after == after
    assert result.differences == ()


@FAST
@given(valid_plans(), st.data())
def test_random_plans_with_a_planted_fault_are_rejected(
    case: tuple[list[str], Environment], data: st.DataObject
) -> None:
    steps, after = case
    fault = data.draw(st.sampled_from(["crush", "marker", "setup", "double_pick", "empty_place", "lost", "argument"]))
    where = data.draw(st.integers(2, len(steps)))
    expected = {
        "crush": IssueKind.UNKNOWN_PRIMITIVE,
        "marker": IssueKind.UNKNOWN_MARKER,
        "setup": IssueKind.SETUP,
        "double_pick": IssueKind.PRECONDITION,
        "empty_place": IssueKind.PRECONDITION,
        "lost": IssueKind.LOST_OBJECT,
        "argument": IssueKind.BAD_ARGUMENT,
    }[fault]
    claimed = after
    if fault == "crush":
        steps = [*steps[:where], 'crush("3")', *steps[where:]]
    elif fault == "marker":
        steps = [*steps[:where], 'move_to_marker("17")', *steps[where:]]
    elif fault == "setup":
        steps = steps[data.draw(st.integers(1, 2)) :]
        if not steps:
            steps = ['move_to_marker("3")']
    elif fault == "double_pick":
        steps = [*HEAD, 'move_to_marker("3")', 'pick("3")', 'move_to_marker("4")', 'pick("4")', *steps[2:]]
    elif fault == "empty_place":
        steps = [*HEAD, 'move_to_marker("2")', 'place("2")', *steps[2:]]
    elif fault == "lost":
        name = str(data.draw(st.sampled_from(COMPLEX.objects)))
        claimed = without(after, name)
    else:
        steps = [*steps[:where], 'push("3", "sideways")', *steps[where:]]
    result = check_plan(make_plan(steps, after=claimed), COMPLEX, REGISTRY, MARKERS)
    assert expected in result.kinds, (fault, steps, result.issues)


@FAST
@given(valid_plans(), st.data())
def test_a_wrong_environment_after_alone_never_rejects(
    case: tuple[list[str], Environment], data: st.DataObject
) -> None:
    steps, after = case
    target = data.draw(st.sampled_from(COMPLEX.objects))
    state = data.draw(st.sampled_from([State.held(), State.on(Entity(name="table")), State(kind=StateKind.OPEN)]))
    claimed = after.with_states({target: state})
    result = check_plan(make_plan(steps, after=claimed), COMPLEX, REGISTRY, MARKERS)
    assert result.ok
    assert result.predicted_after == after
    assert (claimed.object_states[str(target)] == after.object_states[str(target)]) == (result.differences == ())

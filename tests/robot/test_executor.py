from leracs.robot import REGISTRY, ExecutionContext, Executor, StepStatus
from leracs.robot.base import Workspace
from leracs.robot.context import MotionConfig
from tests.robot.fakes import FakeMarkers, FakeRobot, marker

MARKERS = {
    "3": marker("3", 0.40, 0.10, 0.045),
    "4": marker("4", 0.40, -0.10, 0.045),
    "2": marker("2", 0.60, 0.15, 0.006, kind="case"),
}
PICK_PLACE = [
    "all_update()",
    "init_constraints()",
    'move_to_marker("3")',
    'grasp("open")',
    'pick("3")',
    'move_to_marker("2")',
    'place("2")',
    "move_camera_state_low()",
]


def make(markers=MARKERS, **kwargs):  # type: ignore[no-untyped-def]
    robot = FakeRobot(markers, **kwargs)
    ctx = ExecutionContext(robot=robot, source=FakeMarkers(markers))
    return robot, ctx, Executor(ctx)


def test_events_per_step_and_success() -> None:
    robot, _, executor = make()
    events = []
    result = executor.run(PICK_PLACE, on_event=events.append)
    assert result.ok and result.completed == len(PICK_PLACE)
    done = [e for e in events if e.status is StepStatus.DONE]
    assert [e.index for e in done] == list(range(len(PICK_PLACE)))
    assert all(e.total == len(PICK_PLACE) for e in events)
    assert robot.held is None
    # The block was carried to the case.
    assert abs(robot.objects["3"][0] - 0.60) < 0.05


def test_unknown_marker_fails_the_step_with_a_reason() -> None:
    _, _, executor = make()
    result = executor.run(["all_update()", 'move_to_marker("9")', "move_camera_state_low()"])
    failure = result.failure
    assert failure is not None and failure.index == 1
    assert failure.reason == "unknown_marker"
    assert 'unknown marker "9"' in failure.message
    assert result.completed == 1


def test_unknown_primitive_is_a_failed_step_not_a_trace() -> None:
    _, _, executor = make()
    result = executor.run(["all_update()", 'crush("3")'])
    assert result.failure is not None and result.failure.reason == "invalid_step"


def test_unreachable_and_workspace() -> None:
    far = {"3": marker("3", 0.78, 0.0, 0.045)}
    _, _, executor = make(far, unreachable_x_m=0.7)
    result = executor.run(["all_update()", 'move_to_marker("3")'])
    assert result.failure is not None and result.failure.reason == "unreachable"

    _, ctx, executor = make()
    ctx.config = MotionConfig(workspace=Workspace(min_m=(0.2, -0.05, 0.0), max_m=(0.8, 0.05, 0.7)))
    result = executor.run(["all_update()", "init_constraints()", 'move_to_marker("3")'])
    assert result.failure is not None and result.failure.reason == "outside_workspace"


def test_grasp_failure_and_drop() -> None:
    markers = dict(MARKERS)
    robot, _, executor = make(markers)
    robot.objects["3"] = robot.objects["3"] + 0.2  # the block is not where the map says
    result = executor.run(PICK_PLACE)
    assert result.failure is not None and result.failure.reason == "grasp_failed"
    assert robot.gripper_state().is_grasped is False

    robot, ctx, executor = make()
    robot.drop_after_moves = 2
    result = executor.run(PICK_PLACE)
    assert result.failure is not None and result.failure.reason == "dropped"
    assert ctx.held is None


def test_cancel_between_steps() -> None:
    _, _, executor = make()
    seen = []

    def on_event(event):  # type: ignore[no-untyped-def]
        seen.append(event)
        if event.index == 2 and event.status is StepStatus.DONE:
            executor.cancel()

    result = executor.run(PICK_PLACE, on_event=on_event)
    assert result.completed == 3
    assert result.failure is not None and result.failure.status is StepStatus.CANCELLED


def test_registry_is_the_default() -> None:
    _, _, executor = make()
    assert executor.registry is REGISTRY

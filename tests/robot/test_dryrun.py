import pytest

from leracs.robot import REGISTRY
from leracs.robot.dryrun import dry_run
from leracs.scene.entities import State, StateKind
from leracs.scene.environment import table_environment
from leracs.scene.settings import make_layout

SIMPLE = table_environment([s.entity for s in make_layout("simple", 0).objects])
FUSE_LAYOUT = make_layout("fuse_rack", 0)
FUSE = table_environment(
    [s.entity for s in FUSE_LAYOUT.objects if s.marker_id is not None],
    {s.entity: State(kind=StateKind.CLOSED) for s in FUSE_LAYOUT.objects if s.name == "fuse_holder"},
)
HEAD = ["all_update()", "init_constraints()"]
PICK_PLACE = [
    *HEAD,
    'move_to_marker("3")',
    'grasp("open")',
    'pick("3")',
    'move_to_marker("2")',
    'place("2")',
    "move_camera_state_low()",
]


def run(steps: list[str], env=SIMPLE):  # type: ignore[no-untyped-def]
    return dry_run(REGISTRY.parse_all(steps), env, REGISTRY)


def test_thesis_pick_and_place_is_clean() -> None:
    result = run(PICK_PLACE)
    assert result.ok, result.issues
    after = result.environment_after
    assert after is not None
    assert str(after.state_of('<red_cube(marker_id:"3")>')) == 'inside_something(<red_case(marker_id:"2")>)'


def test_tower_effect() -> None:
    steps = [
        *HEAD,
        'move_to_marker("4")',
        'grasp("open")',
        'pick("4")',
        'move_to_marker("3")',
        'place("3")',
    ]
    result = run(steps)
    assert result.ok
    assert result.environment_after is not None
    assert (
        str(result.environment_after.state_of('<blue_cube(marker_id:"4")>'))
        == 'on_something(<red_cube(marker_id:"3")>)'
    )


@pytest.mark.parametrize(
    ("steps", "fragment"),
    [
        ([*HEAD, 'move_to_marker("9")'], 'unknown marker "9"'),
        (
            [*HEAD, 'move_to_marker("3")', 'pick("3")', 'move_to_marker("4")', 'pick("4")'],
            "pick while holding",
        ),
        ([*HEAD, 'move_to_marker("3")', 'pick("3")', 'pick("3")'], "two grasps in a row"),
        ([*HEAD, 'move_to_marker("3")', 'pick("3")', 'grasp("close")'], "two grasps in a row"),
        ([*HEAD, 'move_to_marker("2")', 'place("2")'], "holds nothing"),
        ([*HEAD, 'pick("3")'], 'move_to_marker("3") first'),
        ([*HEAD, 'move_to_marker("2")', 'pick("2")'], "cannot be picked"),
        (
            [*HEAD, 'move_to_marker("3")', 'pick("3")', 'move_to_marker("4")', 'grasp("open")'],
            "would drop",
        ),
        (
            [*HEAD, 'move_to_marker("3")', 'pick("3")', 'move_to_marker("3")', 'place("3")'],
            "in the hand",
        ),
        ([*HEAD, 'move_to_marker("3")', 'pick("3")', 'push("4", "left")'], "push while holding"),
        ([*HEAD, "hand_over()"], "holds nothing"),
        ([*HEAD, 'move_to_marker("3")', 'opendrawer("3")'], "not a drawer"),
    ],
)
def test_planted_faults_are_caught(steps: list[str], fragment: str) -> None:
    result = run(steps)
    assert not result.ok
    assert any(fragment in str(issue) for issue in result.issues), result.issues


def test_case_holds_two_then_is_full() -> None:
    env = table_environment([s.entity for s in make_layout("complex", 0).objects])
    steps = list(HEAD)
    for block in ("3", "4", "5"):
        steps += [
            f'move_to_marker("{block}")',
            'grasp("open")',
            f'pick("{block}")',
            'move_to_marker("2")',
            'place("2")',
        ]
    result = run(steps, env)
    assert [i.step for i in result.issues] == [len(steps)]
    assert "is full" in result.issues[0].message


def test_cannot_pick_from_under_a_tower() -> None:
    steps = [
        *HEAD,
        'move_to_marker("4")',
        'pick("4")',
        'move_to_marker("3")',
        'place("3")',
        'move_to_marker("3")',
        'pick("3")',
    ]
    result = run(steps)
    assert any("is under" in i.message for i in result.issues)


def test_fuse_rack_needs_open_drawer() -> None:
    closed = [*HEAD, 'move_to_marker("2")', 'pick("2")', 'move_to_marker("0")', 'place("0")']
    assert any("is closed" in i.message for i in run(closed, FUSE).issues)
    thesis = [
        *HEAD,
        'move_to_marker("0")',
        'opendrawer("0")',
        'move_to_marker("4")',
        'opendrawer("4")',
        'move_to_marker("2")',
        'grasp("open")',
        'pick("2")',
        'move_to_marker("0")',
        'place("0")',
        'grasp("open")',
        "move_camera_state_low()",
    ]
    result = run(thesis, FUSE)
    assert result.ok, result.issues
    after = result.environment_after
    assert after is not None
    assert str(after.state_of('<fuse_holder(marker_id:"4")>')) == "open()"
    assert str(after.state_of('<dummy_fuse(marker_id:"2")>')) == 'inside_something(<fuse_holder(marker_id:"0")>)'

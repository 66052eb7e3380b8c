import pytest

from leracs.errors import LeracsError
from leracs.robot import REGISTRY, Call
from leracs.robot.registry import PrimitiveError

# Steps as the thesis's model wrote them (App. 6.1.3 examples, Fig. 17, App. 9).
THESIS_STEPS = {
    "all_update()": Call("all_update"),
    "init_constraints()": Call("init_constraints"),
    'move_to_marker("3")': Call("move_to_marker", ("3",)),
    'self.move_to_marker(\\"1\\")': Call("move_to_marker", ("1",)),
    'grasp(\\"open\\")': Call("grasp", ("open",)),
    'pick(\\"0\\")': Call("pick", ("0",)),
    'push(\\"1\\", [\\"right\\", \\"right\\"])': Call("push", ("1", ("right", "right"))),
    'push("1", ["right", "right"])': Call("push", ("1", ("right", "right"))),
    'push("4", "left")': Call("push", ("4", ("left",))),
    "move_to_marker(`3`)": Call("move_to_marker", ("3",)),
    "grasp(`open`)": Call("grasp", ("open",)),
    'opendrawer(\\"4\\")': Call("opendrawer", ("4",)),
    'opendrawer("0")': Call("opendrawer", ("0",)),
    "place('2')": Call("place", ("2",)),
    "pick(3)": Call("pick", ("3",)),
    "move_camera_state_low()": Call("move_camera_state_low"),
    "hand_over()": Call("hand_over"),
}


@pytest.mark.parametrize("text", list(THESIS_STEPS))
def test_thesis_steps_parse(text: str) -> None:
    assert REGISTRY.parse(text) == THESIS_STEPS[text]


@pytest.mark.parametrize(
    ("text", "fragment"),
    [
        ('crush("3")', "unknown primitive crush(); known: all_update, init_constraints"),
        ("pick()", "pick(marker_id) takes 1 argument, got 0"),
        ('pick("3", "4")', "takes 1 argument, got 2"),
        ('push("1", "up")', "unknown direction 'up'; allowed: forward, backward, left, right"),
        ('push("1", [])', "a direction or a list of directions"),
        ('grasp("maybe")', "must be one of open, close"),
        ('pick("red")', 'must be a marker id such as "3"'),
        ('pick(["3"])', "marker id"),
        ("pick", "expected name(arguments)"),
        ('pick("3"', "cannot read the arguments"),
        ('pick("3" "4")', "missing ','"),
        ('pick("3") and more', "unexpected text after the call"),
        ("__import__('os').system('ls')", "unexpected text after the call"),
    ],
)
def test_bad_steps_are_one_line_errors(text: str, fragment: str) -> None:
    with pytest.raises(LeracsError) as info:
        REGISTRY.parse(text)
    message = str(info.value)
    assert fragment in message
    assert "\n" not in message


def test_parse_all_names_the_step() -> None:
    with pytest.raises(PrimitiveError, match=r"^step 2: unknown primitive crush\(\)"):
        REGISTRY.parse_all(["all_update()", 'crush("3")'])


def test_call_str_round_trips() -> None:
    for call in THESIS_STEPS.values():
        assert REGISTRY.parse(str(call)) == call

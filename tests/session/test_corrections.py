import pytest

from leracs.scene.entities import Entity, State
from leracs.scene.environment import table_environment
from leracs.session.corrections import EnvironmentFeedbackError, revise_environment

RED = Entity(name="red_cube", marker_id="3")
BLUE = Entity(name="blue_cube", marker_id="4")
RED_CASE = Entity(name="red_case", marker_id="2")
BLUE_CASE = Entity(name="blue_case", marker_id="1")
ENV = table_environment([RED, BLUE, RED_CASE, BLUE_CASE])


def test_the_thesis_example_swaps_marker_ids() -> None:
    revised = revise_environment(ENV, "The red cube is marker 4").environment
    assert revised.by_marker("4") == Entity(name="red_cube", marker_id="4")
    assert revised.by_marker("3") == Entity(name="blue_cube", marker_id="3")
    assert len(revised.objects) == 4


def test_rename_by_marker_and_state_changes() -> None:
    revision = revise_environment(
        ENV, "marker 4 is the green cube. the red cube is in the blue box; block 4 is on the red cube"
    )
    env = revision.environment
    green = Entity(name="green_cube", marker_id="4")
    assert green in env.objects and BLUE not in env.objects
    assert env.state_of(RED) == State.inside(BLUE_CASE)
    assert env.state_of(green) == State.on(RED)
    assert len(revision.changes) == 3


def test_add_and_remove_objects() -> None:
    env = revise_environment(ENV, "there is a yellow rectangle with marker 5 and there is no blue cube").environment
    assert Entity(name="yellow_rectangle", marker_id="5") in env.objects
    assert BLUE not in env.objects and str(BLUE) not in env.object_states


def test_json_replaces_the_environment() -> None:
    other = table_environment([RED])
    assert revise_environment(ENV, other.dumps()).environment == other


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("the cube is in the red case", "fits 2 objects"),
        ("the purple cube is on the table", "no object fits"),
        ("remove marker 9", "no object has marker 9"),
        ("make it nicer", "cannot read"),
    ],
)
def test_what_cannot_be_applied_says_why(text: str, message: str) -> None:
    with pytest.raises(EnvironmentFeedbackError, match=message):
        revise_environment(ENV, text)

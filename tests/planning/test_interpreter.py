"""The interpreter: image -> Environment, checked against the detected markers."""

from __future__ import annotations

from pathlib import Path

import pytest

from leracs.planning.chat.base import ChatError, ChatImage
from leracs.planning.chat.scripted import ScriptedChatModel
from leracs.planning.conversation import FeedbackLimitError
from leracs.planning.interpreter import Interpreter, environment_json_schema, environment_problems
from leracs.scene.environment import Environment
from tests.planning.conftest import setting_environment, thesis

IMAGE = ChatImage(data=b"\x89PNG not really")
FIG17 = thesis("fig17_environment.txt")
MARKERS = ["0", "1", "2", "3", "4", "5"]


def test_fig17_reply_is_read_and_matches_the_markers() -> None:
    model = ScriptedChatModel([FIG17])
    outcome = Interpreter(model).interpret(IMAGE, MARKERS)
    assert outcome.ok and outcome.repairs == 0
    assert outcome.environment is not None
    assert outcome.environment.canonical() == setting_environment("complex").canonical()
    query = model.requests[0].messages[-1]
    assert query.images == (IMAGE,)
    assert model.requests[0].reply_format is not None
    assert model.requests[0].reply_format.json_schema == environment_json_schema()


def test_a_wrong_marker_goes_back_to_the_model() -> None:
    wrong = FIG17.replace("<blue_cube(marker_id:`4`)>", "<blue_cube(marker_id:`7`)>")
    model = ScriptedChatModel([wrong, FIG17])
    outcome = Interpreter(model).interpret(IMAGE, MARKERS)
    assert outcome.ok and outcome.repairs == 1
    problem = outcome.problems[0]
    assert 'marker "4" was detected in the image but no object carries it' in problem
    assert 'carries marker "7", which was not detected' in problem
    assert model.requests[1].messages[-1].content.startswith("Your last reply cannot be used:")
    # the image is still in the conversation the repair is sent with
    assert any(m.images for m in model.requests[1].messages)


def test_an_unreadable_description_is_refused_after_the_repairs() -> None:
    broken = thesis("app6_2_2_environment.txt")  # the thesis's own unparsable reply
    outcome = Interpreter(ScriptedChatModel([broken, broken]), max_repairs=1).interpret(IMAGE)
    assert not outcome.ok and outcome.environment is None
    assert outcome.question.startswith("The environment could not be read after 1 automatic repair: ")


def test_feedback_revises_the_environment_at_most_four_times() -> None:
    model = ScriptedChatModel([FIG17] * 5)
    interpreter = Interpreter(model)
    interpreter.interpret(IMAGE, MARKERS)
    for _ in range(4):
        assert interpreter.feedback("the green rectangle is marker 0").ok
    assert "the green rectangle is marker 0" in model.requests[-1].messages[-1].content
    with pytest.raises(FeedbackLimitError, match="at most 4 feedback rounds per environment"):
        interpreter.feedback("again")


@pytest.mark.parametrize(
    ("text", "fragment"),
    [
        (
            '{"assets": ["<table>"], "asset_states": {}, "objects": ["<red_cube(marker_id:3)>"], "object_states": {}}',
            "has no state",
        ),
        (
            '{"assets": ["<table>"], "asset_states": {}, "objects": ["<red_cube(marker_id:3)>"],'
            ' "object_states": {"<red_cube(marker_id:3)>": "on_something(<shelf>)"}}',
            "<shelf> is not listed",
        ),
        (
            '{"assets": ["<table>"], "asset_states": {},'
            ' "objects": ["<red_cube(marker_id:3)>", "<blue_cube(marker_id:3)>"],'
            ' "object_states": {"<red_cube(marker_id:3)>": "on_something(<table>)",'
            ' "<blue_cube(marker_id:3)>": "on_something(<table>)"}}',
            'marker "3" is on 2 objects',
        ),
    ],
)
def test_environment_problems(text: str, fragment: str) -> None:
    problems = environment_problems(Environment.loads(text))
    assert any(fragment in p for p in problems), problems


def test_images_from_files(tmp_path: Path) -> None:
    path = tmp_path / "snap.png"
    path.write_bytes(b"\x89PNG")
    model = ScriptedChatModel([FIG17])
    Interpreter(model).interpret(path)
    assert model.requests[0].messages[-1].images[0].data == b"\x89PNG"
    with pytest.raises(ChatError, match=r"only \.png, \.jpg and \.jpeg"):
        ChatImage.from_file(tmp_path / "snap.gif")
    with pytest.raises(ChatError, match="cannot read image"):
        ChatImage.from_file(tmp_path / "missing.png")

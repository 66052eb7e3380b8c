"""The vision-model interpreter on the simulated rig, with a scripted chat model."""

from __future__ import annotations

import pytest

from leracs.planning.chat.scripted import ScriptedChatModel
from leracs.scene.environment import EnvironmentFormatError
from leracs.session.corrections import revise_environment
from leracs.session.llm_interpreter import LLMInterpreter
from leracs.session.rig import RigConfig
from leracs.session.sim_rig import SimRig


@pytest.fixture(scope="module")
def rig() -> SimRig:
    return SimRig.create(RigConfig(setting="simple", camera="top"), markers="ground_truth")


def test_the_model_names_the_objects_and_takes_feedback(rig: SimRig) -> None:
    truth = rig.ground_truth()
    assert truth is not None
    swapped = revise_environment(truth, "the red cube is marker 4").environment
    model = ScriptedChatModel([truth.dumps(), "```json\n" + swapped.dumps() + "\n```"])
    interpreter = LLMInterpreter(model, name="scripted")
    seen = interpreter.observe(rig.frame(), rig)
    assert seen.source == "scripted" and seen.environment.same_as(truth)
    assert sorted(seen.markers) == ["1", "2", "3", "4"]
    assert model.requests[0].messages[-1].images  # the annotated snapshot was sent
    revised = interpreter.revise(seen.environment, "the red cube is marker 4")
    assert revised.by_marker("4").name == "red_cube"  # type: ignore[union-attr]
    assert len(model.requests) == 2


def test_an_unusable_reply_falls_back_to_perception_and_says_so(rig: SimRig) -> None:
    model = ScriptedChatModel(["I see some blocks."] * 3 + ["still prose"] * 3)
    interpreter = LLMInterpreter(model, name="scripted")
    seen = interpreter.observe(rig.frame(), rig)
    assert seen.source == "perception" and "no usable environment" in seen.notes[-1]
    with pytest.raises(EnvironmentFormatError, match="could not revise"):
        interpreter.revise(seen.environment, "look again")
    silent = LLMInterpreter(ScriptedChatModel([]), name="scripted")  # a server that fails
    seen = silent.observe(rig.frame(), rig)
    assert seen.source == "perception" and "could not be asked" in seen.notes[-1]

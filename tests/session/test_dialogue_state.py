"""The session keeps its dialogue state (last plan, its question, approval, what moved)."""

from pathlib import Path

from leracs.session.state import DialogueState
from tests.session.conftest import fake_service


def test_the_dialogue_state_follows_plans_approval_and_execution(tmp_path: Path) -> None:
    service = fake_service(tmp_path)
    session = service.create_session()
    assert session.dialogue == DialogueState()
    session.snapshot()
    session.approve()
    session.instruction("crush the red cube")
    assert session.dialogue.question.startswith("I do not understand") and session.dialogue.slot == ""
    assert session.dialogue.plan_id == session.plan_id and not session.dialogue.approved
    session.feedback("put the red cube in the red case")
    assert session.dialogue.question == "" and session.dialogue.plan_id == session.plan_id
    session.approve()
    assert session.dialogue.approved
    assert session.execute().goal_reached
    assert session.dialogue.moved == ["3"]  # pick("3"); place moves what is already held
    service.close()

    resumed = fake_service(tmp_path).session(session.id)
    assert resumed.dialogue.plan_id == session.plan_id and resumed.dialogue.approved

import io
from pathlib import Path

from leracs.session.machine import State
from leracs.ui.terminal import TerminalChat
from tests.session.conftest import fake_service


def _chat(tmp_path: Path, script: str) -> tuple[str, object, object]:
    service = fake_service(tmp_path)
    out = io.StringIO()
    result = TerminalChat(service, input_stream=io.StringIO(script), output=out).run()
    return out.getvalue(), result, service


def test_piped_conversation_like_fig_17(tmp_path: Path) -> None:
    text, result, service = _chat(tmp_path, "\nput the red cube in the red case\n\n")
    lines = text.splitlines()
    assert lines[0].startswith("[Session started")
    assert "Robot: Snapshot 0 from the top camera: markers 1, 2, 3, 4." in lines
    assert any(line.startswith("Robot: {") for line in lines)  # the environment as JSON
    assert "Robot: Feedback for environment (return empty if satisfied, type 'q' to quit)" in lines
    assert "Robot: Environment approved. Enter task instructions." in lines
    assert "You: put the red cube in the red case" in lines  # piped answers are echoed
    assert any('pick("3")' in line and "pick the red cube." in line for line in lines)
    assert "Robot: Provide feedback for the instructions, or press Enter to approve." in lines
    assert any(line.startswith("Robot: Plan approved and saved as") for line in lines)
    bars = [line for line in lines if line.startswith("[#")]
    assert len(bars) == 8 and bars[-1].startswith("[########################]  8/8 done")
    assert any(line.startswith("Robot: Goal reached: 8/8 steps") for line in lines)
    assert lines[-2:] == ["You: ", "Robot: Goodbye."]  # the end of input quits
    assert result.goal_reached  # type: ignore[attr-defined]
    session = service.session(result.session_id)  # type: ignore[attr-defined]
    assert session.machine.state is State.AWAITING_INSTRUCTION


def test_q_quits_and_errors_are_one_line(tmp_path: Path) -> None:
    text, result, _ = _chat(tmp_path, "paint the table\n\nq\nnever read\n")
    assert "Robot: (!) I could not apply that: cannot read 'paint the table'" in text
    assert "Robot: Goodbye." in text and "never read" not in text
    assert not result.goal_reached  # type: ignore[attr-defined]


def test_a_plan_that_asks_a_question_is_not_approved(tmp_path: Path) -> None:
    text, result, _ = _chat(tmp_path, "\ncrush the cube\n\nput the red cube in the red case\n\n")
    assert "Robot: I do not understand 'crush the cube'" in text
    assert "Robot: (!) the planner asks" in text
    assert result.goal_reached  # type: ignore[attr-defined]  # the rephrased instruction as feedback

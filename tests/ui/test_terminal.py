import io
from pathlib import Path

from leracs.robot.base import Pose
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
    text, result, _ = _chat(tmp_path, "marker 9 is the green cube\n\nq\nnever read\n")
    assert "Robot: (!) I could not apply that: no object has marker 9" in text
    assert "Robot: Goodbye." in text and "never read" not in text
    assert not result.goal_reached  # type: ignore[attr-defined]


def test_a_plan_that_asks_a_question_is_not_approved(tmp_path: Path) -> None:
    text, result, _ = _chat(tmp_path, "\ncrush the cube\n\nput the red cube in the red case\n\n")
    assert "Robot: I do not understand 'crush the cube'" in text
    assert "Robot: (!) the planner asks" in text
    assert result.goal_reached  # type: ignore[attr-defined]  # the rephrased instruction as feedback


def test_the_terminal_shows_a_recovery_as_it_happens(tmp_path: Path) -> None:
    import numpy as np

    from leracs.session.events import Message

    service = fake_service(tmp_path)
    robot = service.rig.robot
    moved: list[bool] = []

    def person(message: Message) -> None:
        # Right after the plan is approved, someone moves the red cube 10 cm.
        approved = message.type == "turn" and message.turn is not None and message.turn.text.startswith("Plan approved")
        if approved and not moved:
            moved.append(True)
            robot.objects["3"] = robot.objects["3"] + np.array([0.0, -0.10, 0.0])  # type: ignore[attr-defined]

    service.listeners.append(person)
    out = io.StringIO()
    script = "\nput the red cube in the red case\n\n\n"  # approve the environment, the plan, the new plan
    result = TerminalChat(service, input_stream=io.StringIO(script), output=out).run()
    lines = out.getvalue().splitlines()
    noticed = next(i for i, line in enumerate(lines) if line.startswith("Robot: Something is not as planned"))
    # Worded for people: the step by what it does, the object by its name.
    assert (
        "step 1 (looking at the markers) failed: the table changed since the plan was made: the red cube moved 10 cm"
        in (lines[noticed])
    )
    # Then, in order: the new look, the new plan, the outcome so far, the question, the user's approval.
    rest = lines[noticed:]
    new_look = next(i for i, line in enumerate(rest) if line.startswith("Robot: Snapshot 1"))
    new_plan = next(i for i, line in enumerate(rest) if line.startswith("Robot: Plan:"))
    stopped = next(i for i, line in enumerate(rest) if line.startswith("Robot: Stopped after 0/8 steps"))
    asked = next(i for i, line in enumerate(rest) if "new plan toward the same goal" in line)
    assert new_look < new_plan < stopped < asked
    assert rest[asked + 1] == "You: "
    assert any(line.startswith("Robot: Goal reached after 1 recovery: 8/8 steps") for line in rest)
    assert result.goal_reached  # type: ignore[attr-defined]


def test_reinit_with_an_object_in_the_hand_asks_first_and_drops_it_only_on_yes(tmp_path: Path) -> None:
    service = fake_service(tmp_path)
    robot = service.rig.robot
    robot.move_to(Pose.at(*robot.objects["3"]))  # type: ignore[attr-defined]
    assert robot.grasp()
    out = io.StringIO()
    TerminalChat(service, input_stream=io.StringIO("/reinit\nn\n/reinit\ny\n"), output=out).run()
    text = out.getvalue()
    assert text.count("Drop it and re-initialise? [y/N]") == 2
    assert "Robot: Not re-initialised; the hand still holds it." in text
    assert "the hand is holding" in text
    assert "was put down there" in text
    assert not robot.gripper_state().is_grasped


def test_reinit_with_an_empty_hand_does_not_ask(tmp_path: Path) -> None:
    text, _, _ = _chat(tmp_path, "/reinit\n")
    assert "Robot: Robot re-initialised: the controller restarted and the arm is back at home." in text
    assert "Drop it" not in text

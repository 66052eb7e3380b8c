"""The session's perception interpreter on the simulated rig: fused views, memory, the demo."""

from __future__ import annotations

import io
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from leracs.perception.camera import Frame
from leracs.session.perception_interpreter import PerceptionInterpreter, ViewingRig
from leracs.session.rig import RigConfig, SimRigConfig
from leracs.session.sim_rig import SimRig
from leracs.sim import World

MakeRig = Callable[..., SimRig]


@pytest.fixture
def make_rig(make_world: Callable[..., World]) -> MakeRig:
    def build(seed: int, camera: str = "wrist") -> SimRig:
        return SimRig(make_world("complex", seed), RigConfig("complex", seed, camera))

    return build


def test_the_top_view_finds_what_the_wrist_image_leaves_out(make_rig: MakeRig) -> None:
    """Regression (session seed 7): the green rectangle lies at the edge of the wrist
    image taken from the low camera state (its marker cut by the edge); the wrist image
    alone may read it or miss it but never misreads it, and with the top camera's frame
    the observation is exact."""
    rig = make_rig(7)
    assert isinstance(rig, ViewingRig)
    frame = rig.frame()
    truth = rig.ground_truth()
    assert truth is not None
    alone = PerceptionInterpreter(fused_cameras=(), survey=False).observe(frame, rig)
    assert truth.differences(alone.environment, case_on_equals_inside=False) in (
        [],
        ['<green_rectangle(marker_id:"0")> is missing'],
    )
    observation = PerceptionInterpreter(survey=False).observe(frame, rig)
    assert truth.differences(observation.environment, case_on_equals_inside=False) == []
    assert observation.camera == "wrist"
    assert "0" in observation.seen and "0" in observation.markers
    assert set(observation.images) == {"rgb", "annotated", "annotated_top"}
    assert observation.images["annotated_top"].shape == frame.rgb.shape
    true_markers = rig.ground_truth_markers()
    assert true_markers is not None
    for key, info in observation.markers.items():
        assert np.linalg.norm(info.position_m - true_markers[key].position_m) < 0.005


class _OneCameraRig:
    """A rig that can only give the frame it was handed (a real wrist camera)."""

    name = "one"
    cameras = ("wrist",)

    def __init__(self, frame: Frame) -> None:
        self._frame = frame

    def frame(self) -> Frame:
        return self._frame

    def survey(self) -> list[Frame]:
        return []


def test_the_survey_finds_a_block_outside_the_view_from_the_low_camera_state() -> None:
    """A cube 34 cm to the side (inside the workspace, outside the wrist image from the
    low camera state): the wrist frame alone misses it, the survey's looks to either side
    find it where it is, and the arm is back at the low camera state afterwards."""
    from leracs.scene.settings import make_layout
    from leracs.sim.perturb import moved, replace_objects

    layout = make_layout("complex", 3)
    objects = [moved(o, 0.42, 0.34) if o.name == "red_cube" else o for o in layout.objects]
    rig = SimRig(World.from_layout(replace_objects(layout, objects)), RigConfig("complex", 3, "wrist"))
    try:
        frame = rig.frame()
        alone = PerceptionInterpreter(fused_cameras=(), survey=False).observe(frame, rig)
        assert "3" not in alone.markers
        surveyed = PerceptionInterpreter(fused_cameras=()).observe(frame, rig)
        truth, true_markers = rig.ground_truth(), rig.ground_truth_markers()
        assert truth is not None and true_markers is not None
        assert truth.differences(surveyed.environment, case_on_equals_inside=False) == []
        assert np.linalg.norm(surveyed.markers["3"].position_m - true_markers["3"].position_m) < 0.005
        assert {"annotated_wrist_1", "annotated_wrist_2"} <= set(surveyed.images)
        low = np.asarray(rig.motion.low_camera)
        assert np.linalg.norm(rig.robot.tcp_pose().position_m - low) < 0.01
    finally:
        rig.close()


def test_a_later_look_surveys_for_a_marker_moved_away_not_for_one_covered(monkeypatch: pytest.MonkeyPatch) -> None:
    """After the first look: a cube put into a case hides the case's marker, which stays
    listed without a survey (another view would not show it); a cube moved out of the view
    from the low camera state leaves its place empty, and the survey finds it there."""
    from leracs.scene.settings import make_layout

    layout = make_layout("complex", 3)
    rig = SimRig(World.from_layout(layout), RigConfig("complex", 3, "wrist"))
    surveys: list[int] = []
    survey = rig.survey
    monkeypatch.setattr(rig, "survey", lambda: surveys.append(1) or survey())
    spec = {o.name: o for o in layout.objects}
    try:
        interpreter = PerceptionInterpreter(fused_cameras=())
        first = interpreter.observe(rig.frame(), rig)
        assert len(surveys) == 1 and {"1", "4"} <= set(first.seen or [])
        case_xy = first.markers["1"].position_m[:2]
        rig.world.set_object_pose(spec["blue_cube"], [*case_xy, 0.05])
        rig.world.step(400)
        covered = interpreter.observe(rig.frame(), rig)
        assert "1" not in (covered.seen or []) and "1" in covered.markers
        assert len(surveys) == 1
        rig.world.set_object_pose(spec["red_cube"], [0.42, 0.34, 0.03])
        rig.world.step(200)
        moved = interpreter.observe(rig.frame(), rig)
        assert len(surveys) == 2
        true_markers = rig.ground_truth_markers()
        assert true_markers is not None
        assert np.linalg.norm(moved.markers["3"].position_m - true_markers["3"].position_m) < 0.005
    finally:
        rig.close()


def test_a_rig_that_cannot_render_other_views_is_described_from_its_frame(make_rig: MakeRig) -> None:
    sim = make_rig(0)
    frame = sim.frame()
    rig = _OneCameraRig(frame)
    interpreter = PerceptionInterpreter()
    assert interpreter.more_frames(frame, rig) == []
    observation = interpreter.observe(frame, rig)
    assert set(observation.images) == {"rgb", "annotated"}
    truth = sim.ground_truth()
    assert truth is not None and observation.environment.canonical() == truth.canonical()


@pytest.mark.parametrize("seed,camera", [(4, "wrist"), (3, "top")])
def test_the_demo_reaches_the_goal_and_sees_what_it_predicted(tmp_path: Path, seed: int, camera: str) -> None:
    """Regression for the session runs: wrist seed 4 placed a block where the wrist image
    cuts its marker; top seed 3 hid the case's marker under the block put in it."""
    from leracs.session.service import ServiceConfig, SessionService
    from leracs.ui.terminal import TerminalChat

    service = SessionService(ServiceConfig(root=tmp_path, rig=SimRigConfig(seed=seed, camera=camera), threaded=False))
    try:
        script = io.StringIO("\nSort the blocks in the cases by color\n\n")
        result = TerminalChat(service, input_stream=script, output=io.StringIO(), echo=True).run()
        outcome = result.outcomes[-1]
        assert outcome.executed, outcome.failure
        assert outcome.differences == []  # the final comparison: observed == predicted
        assert result.goal_reached
        truth = service.rig.ground_truth()
        assert truth is not None
        states = {str(k): str(v) for k, v in truth.object_states.items()}
        assert states['<red_cube(marker_id:"3")>'] == 'inside_something(<red_case(marker_id:"2")>)'
        assert states['<blue_cube(marker_id:"4")>'] == 'inside_something(<blue_case(marker_id:"1")>)'
    finally:
        service.close()

"""The conditions of the validation experiment: each does what it says, seeded, on a real world."""

from __future__ import annotations

import numpy as np
import pytest

from leracs.errors import UsageError
from leracs.experiments.conditions import (
    CONDITION_NAMES,
    Combined,
    check_condition,
    make_condition,
    parse_conditions,
    task_environment,
)
from leracs.experiments.conditions.disturbance import Disturbance
from leracs.perception.sim_camera import SimCamera
from leracs.scene.settings import make_layout
from leracs.session.events import StepEventModel
from leracs.sim import World
from leracs.sim.perturb import object_geoms


def test_names_parse_and_combine() -> None:
    assert CONDITION_NAMES == ("clean", "sensor", "lighting", "calibration", "physics", "clutter", "disturbance")
    assert parse_conditions("clean, Sensor+clutter,clean") == ("clean", "sensor+clutter")
    combined = make_condition("sensor+clutter", 7)
    assert isinstance(combined, Combined) and combined.label == "sensor+clutter"
    with pytest.raises(UsageError, match="unknown condition 'fog'"):
        check_condition("fog")
    with pytest.raises(UsageError, match="names a part twice"):
        check_condition("sensor+sensor")


def test_a_condition_draws_the_same_trouble_for_the_same_trial_and_another_for_another() -> None:
    layout = make_layout("complex", 3)
    a, b, c = (make_condition("physics", s).layout(layout) for s in (11, 11, 12))
    assert a == b and a != c


def test_calibration_moves_what_perception_believes_not_the_image() -> None:
    with World.from_layout(make_layout("simple", 4)) as world:
        frame = SimCamera(world, "top").frame()
        condition = make_condition("calibration", 5)
        seen = condition.frame(frame)
        assert np.array_equal(seen.rgb, frame.rgb)
        shift_mm = 1000 * np.linalg.norm(seen.T_world_camera[:3, 3] - frame.T_world_camera[:3, 3])
        assert 2.0 <= shift_mm <= 5.0 + 1e-6
        cos = (np.trace(seen.T_world_camera[:3, :3].T @ frame.T_world_camera[:3, :3]) - 1) / 2
        assert 0.5 <= np.degrees(np.arccos(min(1.0, cos))) <= 1.5 + 1e-6
        assert 0.01 <= abs(seen.K[0, 0] / frame.K[0, 0] - 1) <= 0.02 + 1e-9
        again = condition.frame(frame)
        assert np.allclose(again.T_world_camera, seen.T_world_camera), "a calibration is wrong the same way"


def test_physics_changes_sizes_friction_and_mass_within_range() -> None:
    layout = make_layout("complex", 2)
    condition = make_condition("physics", 9)
    changed = condition.layout(layout)
    for before, after in zip(layout.objects, changed.objects, strict=True):
        ratio = after.size_m[0] / before.size_m[0]
        assert 0.9 - 1e-9 <= ratio <= 1.1 + 1e-9
    with World.from_layout(layout) as plain, World.from_layout(changed) as world:
        condition.world(world)
        spec, plain_spec = changed.by_marker(3), layout.by_marker(3)
        factor = condition.applied["objects"][spec.name]
        assert 0.5 <= factor["mass_scale"] <= 1.5 and 0.7 <= factor["friction_scale"] <= 1.3
        mass = world.model.body_subtreemass[world.body_id(spec)]
        plain_mass = plain.model.body_subtreemass[plain.body_id(plain_spec)]
        assert mass == pytest.approx(plain_mass * factor["mass_scale"], rel=1e-3)  # the marker plate scales too
        geom, plain_geom = object_geoms(world, spec)[0], object_geoms(plain, plain_spec)[0]
        friction = world.model.geom_friction[geom, 0] / plain.model.geom_friction[plain_geom, 0]
        assert friction == pytest.approx(factor["friction_scale"], rel=1e-3)  # applied is rounded


def test_clutter_builds_a_table_with_unmarked_distractors_stacked_or_cased_blocks() -> None:
    layout = make_layout("complex", 8)
    condition = make_condition("clutter", 21)
    cluttered = condition.layout(layout)
    distractors = [o for o in cluttered.objects if o.marker_id is None]
    assert 1 <= len(distractors) <= 2
    assert "stacked" in condition.applied or "starts_inside" in condition.applied
    assert "touching" in condition.applied and "near_edge" in condition.applied
    with World.from_layout(cluttered) as world:
        world.step(300)
        truth = world.ground_truth_environment()
        task = task_environment(truth)
        assert len(task.objects) == len(truth.objects) - len(distractors)
        assert all(o.marker_id is not None for o in task.objects)
        states = {str(s) for s in task.object_states.values()}
        assert any(
            s.startswith(
                (
                    "inside_something",
                    "on_something(<yellow",
                    "on_something(<green",
                    "on_something(<red_cube",
                    "on_something(<blue_cube",
                )
            )
            for s in states
        ), states


def test_disturbance_moves_an_object_5_to_15_cm_or_takes_it_away() -> None:
    layout = make_layout("simple", 6)
    with World.from_layout(layout) as world:
        moved = Disturbance(3, kind="moved")
        spec = layout.by_marker(3)
        before = world.object_position_m(spec)
        moved.before_execution(world, ["3"])
        after = world.object_position_m(spec)
        assert moved.disturbance == "moved" and not moved.excluded and not moved.taken
        assert 0.045 <= float(np.linalg.norm(after[:2] - before[:2])) <= 0.155
        taken = Disturbance(3, kind="taken")
        taken.before_execution(world, ["4"])
        # The trial decides the exclusion from its goal: an alternative may still reach it.
        assert taken.taken == {"4"} and not taken.excluded and taken.disturbance == "taken"
        assert world.object_position_m(layout.by_marker(4))[2] < -0.5, "off the table"


PLAN = [
    "all_update()",
    "init_constraints()",
    'move_to_marker("3")',
    'grasp("open")',
    'pick("3")',
    'move_to_marker("2")',
    'place("2")',
    "move_camera_state_low()",
]


def _event(index: int, status: str) -> StepEventModel:
    return StepEventModel(run=0, index=index, total=len(PLAN), call=PLAN[index], status=status)


def test_an_object_is_moved_during_the_execution_as_the_arm_sets_off_toward_it() -> None:
    layout = make_layout("simple", 6)
    with World.from_layout(layout) as world:
        disturbance = Disturbance(3, kind="moved")
        spec = layout.by_marker(3)
        before = world.object_position_m(spec)
        disturbance.before_execution(world, ["3", "2"], PLAN)
        assert np.allclose(world.object_position_m(spec), before), "nothing happens at approval"
        disturbance.on_step(world, _event(0, "running"))
        disturbance.on_step(world, _event(0, "done"))  # the plan's look sees the table as approved
        disturbance.on_step(world, _event(1, "running"))
        assert np.allclose(world.object_position_m(spec), before) and not disturbance.disturbance
        disturbance.on_step(world, _event(2, "running"))  # move_to_marker("3")
        after = world.object_position_m(spec)
        assert disturbance.disturbance == "moved" and disturbance.applied["object"] == spec.name
        assert 0.045 <= float(np.linalg.norm(after[:2] - before[:2])) <= 0.155
        disturbance.on_step(world, _event(5, "running"))
        assert np.allclose(world.object_position_m(spec), after), "once"


def test_a_held_object_slips_once_during_transport_and_lands_upright_on_the_table() -> None:
    from leracs.robot.base import Pose
    from leracs.robot.mujoco_robot import MujocoRobot

    layout = make_layout("simple", 6)
    with World.from_layout(layout) as world:
        world.step(300)
        robot = MujocoRobot(world)
        disturbance = Disturbance(3, kind="slip")
        disturbance.attach(robot)
        disturbance.before_execution(world, ["3", "2"], PLAN)
        spec = layout.by_marker(3)
        top = world.object_position_m(spec) + np.array([0.0, 0.0, 0.5 * spec.size_m[2]])
        robot.open_gripper()
        robot.move_to(Pose.at(*(top + np.array([0.0, 0.0, 0.08]))), approach="lift")
        robot.move_to(Pose.at(*(top - np.array([0.0, 0.0, 0.02]))))
        assert robot.grasp(width_m=0.0, force_n=60.0)
        for i in range(5):
            disturbance.on_step(world, _event(i, "running"))
            disturbance.on_step(world, _event(i, "done"))
        robot.move_to(Pose.at(*(top + np.array([0.0, 0.0, 0.10]))))
        assert not disturbance.disturbance, "no slip before the transport"
        disturbance.on_step(world, _event(5, "running"))
        robot.move_to(Pose.at(0.5, 0.15, 0.25))
        assert disturbance.disturbance == "slip" and disturbance.applied["object"] == spec.name
        assert not robot.gripper_state().is_grasped
        world.step(200)
        position, quat = world.object_pose(spec)
        assert abs(position[2] - 0.5 * spec.size_m[2]) < 0.01, "on the table"
        assert abs(quat[1]) < 0.05 and abs(quat[2]) < 0.05, "upright"


def test_a_plan_that_picks_nothing_is_disturbed_by_a_move_instead_of_a_slip() -> None:
    with World.from_layout(make_layout("simple", 6)) as world:
        disturbance = Disturbance(3, kind="slip")
        disturbance.before_execution(world, ["3"], ["all_update()", 'push("3", ["left"])'])
        assert disturbance.kind == "moved"


def test_sensor_noise_and_lighting_come_from_the_shared_appearance_module() -> None:
    with World.from_layout(make_layout("simple", 1)) as world:
        frame = SimCamera(world, "top").frame()
    sensor = make_condition("sensor", 4)
    seen = sensor.frame(frame)
    assert seen.rgb.shape == frame.rgb.shape and not np.array_equal(seen.rgb, frame.rgb)
    assert seen.depth is not None and frame.depth is not None
    assert not np.allclose(seen.depth, frame.depth)
    looks = make_condition("lighting", 4).appearance()
    assert set(looks) == {"lighting", "paint"} and 1 <= len(looks["lighting"].lights) <= 3

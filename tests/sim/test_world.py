"""Building and stepping the world of every setting."""

from __future__ import annotations

from collections.abc import Callable

import mujoco
import numpy as np
import pytest

from leracs.errors import UsageError
from leracs.scene import SETTINGS, make_layout
from leracs.scene.layout import ObjectKind, ObjectSpec
from leracs.sim import CAMERAS, World
from leracs.sim.arm import ARM_JOINTS, GRIPPER_ACTUATOR, TCP_OFFSET_M, fr3_model_path
from leracs.sim.objects import body_name

MakeWorld = Callable[..., World]


@pytest.mark.parametrize("setting", list(SETTINGS))
@pytest.mark.parametrize("seed", [0, 1, 3])
def test_one_second_of_physics_is_quiet_and_nothing_moves(make_world: MakeWorld, setting: str, seed: int) -> None:
    world = make_world(setting, seed)
    before = {s.name + str(s.marker_id): world.object_position_m(s) for s in world.layout.objects}
    q_before = world.arm_joint_positions()
    world.step(500)
    assert world.time_s == pytest.approx(1.0)
    assert world.warnings() == {}
    for spec in world.layout.objects:
        moved = np.linalg.norm(world.object_position_m(spec) - before[spec.name + str(spec.marker_id)])
        assert moved < 0.002, f"{spec.name} moved {moved * 1000:.2f} mm"
    assert np.abs(world.arm_joint_positions() - q_before).max() < 1e-3


@pytest.mark.parametrize("setting", list(SETTINGS))
def test_objects_start_at_their_layout_poses(make_world: MakeWorld, setting: str) -> None:
    world = make_world(setting, 2)
    for spec in world.layout.objects:
        pos, quat = world.object_pose(spec)
        expected = np.array(spec.position_m) + np.array([0.0, 0.0, spec.size_m[2] / 2])
        np.testing.assert_allclose(pos, expected, atol=1e-9)
        yaw = 2 * np.arctan2(quat[3], quat[0])
        assert yaw == pytest.approx(spec.yaw_rad, abs=1e-9)


def test_arm_starts_at_home_with_the_gripper_open(make_world: MakeWorld) -> None:
    world = make_world("complex")
    home = world.model.key("home").qpos[:7]
    np.testing.assert_allclose(world.arm_joint_positions(), home)
    assert world.data.ctrl[world.model.actuator(GRIPPER_ACTUATOR).id] == 255
    gap = world.data.qpos[7] + world.data.qpos[8]
    assert gap == pytest.approx(0.08)
    tcp, rot = world.tcp_pose()
    hand = world.data.body("hand")
    np.testing.assert_allclose(tcp, hand.xpos + hand.xmat.reshape(3, 3)[:, 2] * TCP_OFFSET_M)
    np.testing.assert_allclose(rot[:, 2], [0, 0, -1], atol=1e-6)


def test_names_follow_the_convention(make_world: MakeWorld) -> None:
    world = make_world("fuse_rack")
    model = world.model
    for joint in (*ARM_JOINTS, "finger_joint1", "finger_joint2"):
        assert model.joint(joint).id >= 0
    assert model.actuator(GRIPPER_ACTUATOR).id >= 0
    assert model.body("hand").id >= 0
    assert model.body("obj_fuse_holder_0").id == world.body_id(world.layout.by_marker(0))
    assert model.body("obj_fuse_rail").id >= 0
    assert model.body("asset_table").id >= 0
    assert model.geom("asset_floor").id >= 0
    assert CAMERAS == world.camera_names == ("wrist", "top", "front")
    assert {model.camera(i).name for i in range(model.ncam)} == set(CAMERAS)
    for spec in world.layout.objects:
        body = model.body(body_name(spec))
        free = spec.kind in (ObjectKind.CUBE, ObjectKind.RECTANGLE, ObjectKind.CASE, ObjectKind.DUMMY_FUSE)
        has_free = any(
            model.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE for j in range(model.njnt) if model.jnt_bodyid[j] == body.id
        )
        assert has_free == free, spec.name


def test_masses_are_those_of_light_blocks_and_heavy_cases(make_world: MakeWorld) -> None:
    world = make_world("complex")
    for spec in world.layout.objects:
        mass = world.model.body_mass[world.body_id(spec)]
        if spec.kind is ObjectKind.CASE:
            assert mass == pytest.approx(0.5)
        else:
            assert 0.05 <= mass <= 0.1


def test_model_comes_from_the_installed_package() -> None:
    path = fr3_model_path()
    assert path.name == "fr3.xml" and "franky_sim" in path.parts
    assert (path.parent / "meshes" / "link0_coll.stl").is_file()


@pytest.mark.parametrize("setting", list(SETTINGS))
def test_fifty_seeds_give_valid_layouts(setting: str) -> None:
    configurations = set()
    for seed in range(50):
        layout = make_layout(setting, seed)
        assert layout.problems() == [], (setting, seed)
        configurations.add(layout.configuration)
    assert len(configurations) >= (1 if setting == "fuse_rack" else 4)


def test_reset_puts_moved_objects_back(make_world: MakeWorld) -> None:
    world = make_world("simple")
    cube = world.layout.by_name("red_cube")
    start = world.object_position_m(cube)
    world.set_object_pose(cube, start + np.array([0.1, 0.0, 0.2]))
    world.step(50)
    assert np.linalg.norm(world.object_position_m(cube) - start) > 0.05
    world.reset()
    np.testing.assert_allclose(world.object_position_m(cube), start)
    assert world.time_s == 0.0


def test_copy_is_independent(make_world: MakeWorld) -> None:
    world = make_world("simple")
    cube = world.layout.by_name("red_cube")
    start = world.object_position_m(cube)
    dry = world.copy()
    try:
        dry.set_object_pose(cube, start + np.array([0.0, 0.0, 0.3]))
        dry.step(10)
        assert dry.time_s > 0 and world.time_s == 0
        np.testing.assert_allclose(world.object_position_m(cube), start)
        assert dry.object_position_m(cube)[2] > start[2] + 0.2
    finally:
        dry.close()


def test_misuse_names_what_is_allowed(make_world: MakeWorld) -> None:
    world = make_world("fuse_rack")
    with pytest.raises(UsageError, match="non-negative"):
        world.step(-1)
    with pytest.raises(UsageError, match="not free"):
        world.set_object_pose(world.layout.by_name("fuse_rail"), (0.5, 0.0, 0.1))
    with pytest.raises(UsageError, match="only fuse_holder"):
        world.drawer_opening_m(world.layout.by_name("dummy_fuse"))
    with pytest.raises(UsageError, match=r"0\.\.0\.08"):
        world.set_drawer_opening(world.layout.by_marker(0), 0.2)
    stranger = ObjectSpec(
        name="red_cube",
        kind=ObjectKind.CUBE,
        colour="red",
        size_m=(0.045,) * 3,
        position_m=(0.5, 0.0, 0.0),
        marker_id=9,
    )
    with pytest.raises(UsageError, match="not in this world; objects: fuse_rail"):
        world.body_id(stranger)
    with pytest.raises(UsageError, match="7 joints"):
        world.set_arm_joint_positions([0.0, 0.0])

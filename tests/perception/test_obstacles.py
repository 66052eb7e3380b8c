"""Unknown obstacles from depth, and fuse holders read past what hangs over them."""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator

import numpy as np
import pytest

from leracs.perception.describe import SceneDescriber, SceneDescription
from leracs.perception.kinds import DRAWER_OPEN_M, DRAWER_OPEN_SLACK_M
from leracs.perception.sim_camera import SimCamera
from leracs.scene.entities import StateKind
from leracs.scene.layout import ObjectKind, ObjectSpec
from leracs.scene.settings import make_layout
from leracs.sim import World
from leracs.sim.perturb import footprint_clear, replace_objects
from tests.perception.poses import set_low_camera_state

MakeWorld = Callable[..., World]


@pytest.fixture
def worlds() -> Iterator[list[World]]:
    made: list[World] = []
    yield made
    for world in made:
        world.close()


def _look(world: World, remembered: SceneDescription | None = None) -> SceneDescription:
    set_low_camera_state(world)
    frames = [SimCamera(world, name).frame() for name in ("wrist", "top")]
    return SceneDescriber().describe_views(frames, remembered=() if remembered is None else remembered.objects)


def _with_box(setting: str, seed: int, size_m: tuple[float, float, float], yaw_rad: float) -> World:
    """*setting*'s layout *seed* with an unmarked grey box on the first free spot of a grid."""
    layout = make_layout(setting, seed)
    for x in np.arange(0.36, 0.70, 0.02):
        for y in np.arange(-0.26, 0.26, 0.02):
            box = ObjectSpec(
                name="box", kind=ObjectKind.CUBE, colour="grey", size_m=size_m,
                position_m=(float(x), float(y), 0.0), yaw_rad=yaw_rad,
            )
            if footprint_clear(box, list(layout.objects), 0.03):
                return World.from_layout(replace_objects(layout, [*layout.objects, box]))
    raise AssertionError("no free spot")


@pytest.mark.parametrize(("setting", "seed"), [("simple", 3), ("complex", 5)])
def test_an_unmarked_box_is_an_obstacle_with_its_footprint_and_height(
    worlds: list[World], setting: str, seed: int
) -> None:
    size = (0.05, 0.035, 0.03)
    world = _with_box(setting, seed, size, 0.5)
    worlds.append(world)
    world.step(200)
    box = world.layout.by_name("box")
    where = world.object_position_m(box)[:2]
    seen = _look(world)
    assert len(seen.obstacles) == 1, seen.obstacles
    (found,) = seen.obstacles
    assert float(np.linalg.norm(found.centre_m - where)) < 0.012
    assert found.size_m[2] == pytest.approx(size[2], abs=0.006)
    long_side, short_side = max(found.size_m[:2]), min(found.size_m[:2])
    assert size[0] - 0.005 <= long_side <= size[0] + 0.02
    assert size[1] - 0.005 <= short_side <= size[1] + 0.02
    # The box is no object of the environment: the objects stay the marked ones.
    assert all(o.marker_id is not None for o in seen.environment.objects)


@pytest.mark.parametrize(("setting", "seed"), [("simple", 1), ("complex", 2), ("fuse_rack", 0)])
def test_a_table_of_marked_objects_and_fixtures_has_no_obstacle(make_world: MakeWorld, setting: str, seed: int) -> None:
    world = make_world(setting, seed)
    world.step(200)
    for spec in world.layout.objects:
        if spec.kind is ObjectKind.FUSE_HOLDER:
            world.set_drawer_opening(spec, 0.06)
    assert _look(world).obstacles == ()


def test_an_object_hanging_over_an_open_drawer_does_not_close_it(make_world: MakeWorld) -> None:
    world = make_world("fuse_rack", 0)
    world.step(200)
    holders = [s for s in world.layout.objects if s.kind is ObjectKind.FUSE_HOLDER]
    for spec in holders:
        world.set_drawer_opening(spec, 0.06)
    first = _look(world)
    for spec in holders:
        seen = first.by_marker(spec.marker_id or 0)
        assert seen is not None and seen.state.kind is StateKind.OPEN
    # The dummy fuse hangs in the air over the first holder's compartment, as in the hand
    # after a lift that stopped short: between the camera and the drawer.
    fuse = next(s for s in world.layout.objects if s.kind is ObjectKind.DUMMY_FUSE)
    holder = holders[0]
    x, y, _ = world.object_position_m(holder)
    c, s = math.cos(holder.yaw_rad), math.sin(holder.yaw_rad)
    world.set_object_pose(fuse, (x - 0.01 * c, y - 0.01 * s, 0.25), (1.0, 0.0, 0.0, 0.0))
    again = _look(world, first)
    seen = again.by_marker(holder.marker_id or 0)
    assert seen is not None
    assert seen.state.kind is StateKind.OPEN, seen.opening_m
    assert seen.opening_m is not None and seen.opening_m >= DRAWER_OPEN_M - DRAWER_OPEN_SLACK_M
    # What hangs over the table is no obstacle on it.
    assert again.obstacles == ()

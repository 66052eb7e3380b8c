"""The ground-truth Environment follows the simulated state."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest

from leracs.scene import Environment
from leracs.scene.entities import State
from leracs.sim import World
from leracs.sim.objects import DRAWER_OPEN_M

MakeWorld = Callable[..., World]


def states(world: World) -> dict[str, str]:
    env = world.ground_truth_environment()
    return {k: str(v) for k, v in env.object_states.items()}


def test_simple_lists_the_thesis_objects_on_the_table(make_world: MakeWorld) -> None:
    env = make_world("simple").ground_truth_environment()
    assert sorted(str(o) for o in env.objects) == sorted(
        [
            '<red_cube(marker_id:"3")>',
            '<blue_cube(marker_id:"4")>',
            '<red_case(marker_id:"2")>',
            '<blue_case(marker_id:"1")>',
        ]
    )
    assert set(env.object_states.values()) == {State.parse("on_something(<table>)")}
    assert [str(a) for a in env.assets] == ["<table>", "<floor>"]
    assert str(env.asset_states["<table>"]) == "on_something(<floor>)"
    assert Environment.loads(env.dumps()) == env


def test_complex_adds_the_rectangles(make_world: MakeWorld) -> None:
    world = make_world("complex", 3)
    env = world.ground_truth_environment()
    assert env.marker_ids() == ["0", "1", "2", "3", "4", "5"]
    assert str(env.by_marker(5)) == '<yellow_rectangle(marker_id:"5")>'
    assert str(env.by_marker(0)) == '<green_rectangle(marker_id:"0")>'
    assert set(states(world).values()) == {"on_something(<table>)"}


def test_fuse_rack_lists_the_objects_of_appendix_9(make_world: MakeWorld) -> None:
    world = make_world("fuse_rack")
    assert states(world) == {
        "<fuse_rail>": "on_something(<table>)",
        "<bus_bars>": "on_something(<fuse_rail>)",
        '<fuse_holder(marker_id:"0")>': "closed()",
        '<fuse_holder(marker_id:"4")>': "closed()",
        '<dummy_fuse(marker_id:"2")>': "on_something(<table>)",
    }


def test_a_block_dropped_over_a_case_is_inside_it(make_world: MakeWorld) -> None:
    world = make_world("simple")
    cube, case = world.layout.by_name("blue_cube"), world.layout.by_name("red_case")
    world.set_object_pose(cube, world.object_position_m(case) + np.array([0.03, -0.02, 0.07]))
    world.step(400)
    assert states(world)[str(cube.entity)] == 'inside_something(<red_case(marker_id:"2")>)'
    assert world.object_position_m(cube)[2] == pytest.approx(0.006 + 0.0225, abs=0.002)
    assert world.warnings() == {}


def test_two_blocks_fit_side_by_side_in_a_case(make_world: MakeWorld) -> None:
    world = make_world("simple")
    case = world.layout.by_name("blue_case")
    centre = world.object_position_m(case)
    for name, dy in (("red_cube", -0.03), ("blue_cube", 0.03)):
        world.set_object_pose(world.layout.by_name(name), centre + np.array([0.0, dy, 0.06]), (1, 0, 0, 0))
    world.step(400)
    inside = 'inside_something(<blue_case(marker_id:"1")>)'
    assert states(world)['<red_cube(marker_id:"3")>'] == inside
    assert states(world)['<blue_cube(marker_id:"4")>'] == inside


def test_a_stacked_block_is_on_the_block_below(make_world: MakeWorld) -> None:
    world = make_world("complex")
    top, base = world.layout.by_name("red_cube"), world.layout.by_name("green_rectangle")
    world.set_object_pose(top, world.object_position_m(base) + np.array([0.005, 0.0, 0.07]))
    world.step(400)
    assert states(world)[str(top.entity)] == 'on_something(<green_rectangle(marker_id:"0")>)'
    assert states(world)[str(base.entity)] == "on_something(<table>)"


def test_an_object_in_the_air_is_on_the_table_by_default_not_held(make_world: MakeWorld) -> None:
    world = make_world("simple")
    cube = world.layout.by_name("red_cube")
    world.set_object_pose(cube, (0.45, -0.3, 0.3))
    assert states(world)[str(cube.entity)] == "on_something(<table>)"


def test_opening_a_drawer_makes_it_open(make_world: MakeWorld) -> None:
    world = make_world("fuse_rack")
    holder = world.layout.by_marker(4)
    world.set_drawer_opening(holder, DRAWER_OPEN_M - 0.005)
    assert states(world)[str(holder.entity)] == "closed()"
    world.set_drawer_opening(holder, DRAWER_OPEN_M)
    assert world.drawer_opening_m(holder) == pytest.approx(DRAWER_OPEN_M)
    world.step(250)
    assert world.drawer_opening_m(holder) == pytest.approx(DRAWER_OPEN_M, abs=0.002)
    assert states(world)[str(holder.entity)] == "open()"
    assert states(world)['<fuse_holder(marker_id:"0")>'] == "closed()"


def test_the_fuse_goes_into_an_open_drawer_only(make_world: MakeWorld) -> None:
    world = make_world("fuse_rack")
    holder, fuse = world.layout.by_marker(0), world.layout.by_marker(2)
    # Closed: the cover is over the compartment and the fuse stays on top.
    world.set_object_pose(fuse, world.drawer_slot_position_m(holder) + np.array([0.0, 0.0, 0.08]))
    world.step(400)
    assert states(world)[str(fuse.entity)] == 'on_something(<fuse_holder(marker_id:"0")>)'
    assert world.object_position_m(fuse)[2] > 0.05
    # Open: it drops onto the compartment floor and rides along when the drawer closes.
    world.reset()
    world.set_drawer_opening(holder, DRAWER_OPEN_M)
    slot = world.drawer_slot_position_m(holder)
    world.set_object_pose(fuse, slot + np.array([0.0, 0.0, 0.04]))
    world.step(400)
    inside = 'inside_something(<fuse_holder(marker_id:"0")>)'
    assert states(world)[str(fuse.entity)] == inside
    np.testing.assert_allclose(world.object_position_m(fuse) - slot, [0, 0, 0.0225], atol=0.003)
    slide = world.model.jnt_dofadr[world.model.joint("obj_fuse_holder_0/slide").id]
    for _ in range(600):
        world.data.qfrc_applied[slide] = -6.0
        world.step()
    world.data.qfrc_applied[slide] = 0.0
    assert world.drawer_opening_m(holder) < 0.001
    assert states(world)[str(fuse.entity)] == inside
    assert states(world)[str(holder.entity)] == "closed()"
    assert world.warnings() == {}


def test_the_fuse_on_the_rail_is_on_the_rail(make_world: MakeWorld) -> None:
    world = make_world("fuse_rack")
    fuse, rail = world.layout.by_marker(2), world.layout.by_name("fuse_rail")
    world.set_object_pose(fuse, world.object_position_m(rail) + np.array([0.0, 0.12, 0.06]))
    world.step(400)
    assert states(world)[str(fuse.entity)] == "on_something(<fuse_rail>)"


def test_handle_is_in_front_of_the_drawer_and_moves_with_it(make_world: MakeWorld) -> None:
    world = make_world("fuse_rack")
    holder = world.layout.by_marker(0)
    closed = world.drawer_handle_position_m(holder)
    assert closed[0] < holder.position_m[0] - holder.size_m[0] / 2
    assert 0.01 < closed[2] < holder.size_m[2]
    world.set_drawer_opening(holder, 0.06)
    np.testing.assert_allclose(world.drawer_handle_position_m(holder), closed - np.array([0.06, 0, 0]), atol=1e-9)


def test_ground_truth_markers_sit_on_the_printed_faces(make_world: MakeWorld) -> None:
    world = make_world("complex")
    markers = world.ground_truth_markers()
    assert sorted(markers) == ["0", "1", "2", "3", "4", "5"]
    for marker, centre in markers.items():
        spec = world.layout.by_marker(int(marker))
        footprint = np.array(spec.position_m[:2])
        np.testing.assert_allclose(centre[:2], footprint, atol=1e-6)
        expected_z = 0.006 if spec.kind.value == "case" else spec.size_m[2]
        assert centre[2] == pytest.approx(expected_z + 0.0005, abs=1e-6)


def test_drawer_geometry_matches_what_the_robot_assumes() -> None:
    """The primitives find a fuse holder's handle and slot from its marker (scene.layout)."""
    import numpy as np

    from leracs.scene.layout import FUSE_HOLDER_HANDLE_FROM_MARKER_M, FUSE_HOLDER_SLOT_FROM_MARKER_M
    from leracs.scene.settings import make_layout
    from leracs.sim import World

    with World.from_layout(make_layout("fuse_rack", 0)) as world:
        markers = world.ground_truth_markers()
        for marker_id in (0, 4):
            spec = world.layout.by_marker(marker_id)
            marker = markers[str(marker_id)]
            handle = world.drawer_handle_position_m(spec) - marker
            slot = world.drawer_slot_position_m(spec) - marker
            assert np.allclose(handle, FUSE_HOLDER_HANDLE_FROM_MARKER_M, atol=0.002)
            assert np.allclose(slot, FUSE_HOLDER_SLOT_FROM_MARKER_M, atol=0.002)

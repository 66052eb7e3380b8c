"""A case whose marker a block covers is found by its colour and depth."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from leracs.perception.locate import locate_box
from leracs.scene.layout import ObjectKind, ObjectSpec
from leracs.scene.settings import make_layout
from leracs.session.perception_interpreter import PerceptionInterpreter
from leracs.session.rig import RigConfig
from leracs.session.service import ServiceConfig, SessionService
from leracs.session.sim_rig import SimRig
from leracs.sim import World
from leracs.sim.objects.case import CASE_WALL_M
from leracs.sim.perturb import moved, replace_objects


def _cube_in_case(turn_rad: float) -> tuple[World, ObjectSpec, np.ndarray]:
    """The complex table (seed 5) with the red case turned by *turn_rad* and the red cube
    in it, 3.4 cm off its centre along the case's x (on its marker)."""
    layout = make_layout("complex", 5)
    case = next(o for o in layout.objects if o.kind is ObjectKind.CASE and o.colour == "red")
    case = case.model_copy(update={"yaw_rad": turn_rad})
    offset = 0.034
    x = case.position_m[0] + offset * math.cos(turn_rad)
    y = case.position_m[1] + offset * math.sin(turn_rad)
    objects = []
    for o in layout.objects:
        if o.name == case.name:
            o = case
        elif o.name == "red_cube":
            o = moved(o, x, y, CASE_WALL_M).model_copy(update={"yaw_rad": turn_rad})
        objects.append(o)
    world = World.from_layout(replace_objects(layout, objects))
    world.step(200)
    return world, case, np.array([x, y])


@pytest.mark.parametrize("turn_rad", [0.0, 0.5])
def test_a_case_with_a_block_on_its_marker_is_found_by_its_colour(turn_rad: float) -> None:
    """The wrist frame shows no case marker, yet the case's walls and floor give its
    centre and turn."""
    world, case, (x, y) = _cube_in_case(turn_rad)
    rig = SimRig(world, RigConfig("complex", 5, "wrist"))
    try:
        frames = [rig.frame(), *rig.survey()]
        found = locate_box(frames, "red", np.array([x, y]), case.size_m)
        assert found is not None
        assert np.linalg.norm(found.centre_xy_m - np.asarray(case.position_m[:2])) < 0.01
        turn = (found.yaw_rad - turn_rad + math.pi / 4) % (math.pi / 2) - math.pi / 4
        assert abs(turn) < math.radians(4)
        assert locate_box(frames, "green", np.array([x, y]), case.size_m) is None  # no green box there
    finally:
        rig.close()


def test_the_chat_places_a_case_the_user_adds_where_the_camera_shows_it(tmp_path: Path) -> None:
    """The user tells the robot about the covered case; its marker goes where the case
    stands (within 1 cm), not under the cube 3.4 cm off its centre."""
    world, case, cube_xy = _cube_in_case(0.3)
    rig = SimRig(world, RigConfig("complex", 5, "wrist"))
    service = SessionService(
        ServiceConfig(root=tmp_path, rig=RigConfig("complex", 5, "wrist"), planner="symbolic", threaded=False),
        rig=rig,
        interpreter=PerceptionInterpreter(),
    )
    try:
        session = service.create_session()
        session.snapshot()
        centre = np.asarray(case.position_m[:2])
        if "2" in session.markers:
            # One survey view reads the marker past the cube's edge (the cube's red over
            # the quiet zone is filled in by the drawn-marks passes): it must be where the case is.
            assert np.linalg.norm(session.markers["2"].position_m[:2] - centre) < 0.01
        session.feedback(
            "there is also a red case with marker 2. the red cube (marker 3) is in the red case (marker 2)"
        )
        assert np.linalg.norm(session.markers["2"].position_m[:2] - centre) < 0.01
        assert np.linalg.norm(cube_xy - centre) > 0.03
    finally:
        service.close()

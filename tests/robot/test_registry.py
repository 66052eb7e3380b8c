import pytest

from leracs.robot import REGISTRY, PrimitiveRegistry
from leracs.robot.calls import Call
from leracs.robot.registry import PrimitiveError

THESIS_ACTIONS = {
    "all_update",
    "init_constraints",
    "move_camera_state_low",
    "move_to_marker",
    "pick",
    "place",
    "push",
    "grasp",
    "opendrawer",
    "hand_over",
}


def test_every_thesis_primitive_is_registered() -> None:
    assert set(REGISTRY.names()) == THESIS_ACTIONS


def test_action_list_has_one_line_per_primitive() -> None:
    lines = REGISTRY.action_list().splitlines()
    assert len(lines) == len(THESIS_ACTIONS)
    assert any(line.startswith("push(marker_id, direction): ") for line in lines)


def test_registering_a_primitive_is_all_it_takes() -> None:
    registry = PrimitiveRegistry()

    @registry.register("wave", description="Wave at the user.")
    def wave(ctx: object, call: Call) -> None:
        return None

    assert registry.parse("wave()") == Call("wave")
    assert "wave(): Wave at the user." in registry.action_list()
    with pytest.raises(PrimitiveError, match="registered twice"):
        registry.register("wave", description="again")(wave)

"""The thesis's ROBOT ACTION LIST (App. 6.1.3), plus opendrawer (App. 9) and hand_over.

Each primitive is registered once in :data:`REGISTRY` with its typed arguments, the line
that prompts show (its docstring), its preconditions and effects on the symbolic state,
and its motion on a :class:`~leracs.robot.base.Robot`. Directions are in the robot base
frame: forward = +x (away from the robot, towards the user), backward = -x, left = +y,
right = -y.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np

from leracs.robot import blocked
from leracs.robot.base import CollisionError, Pose, RobotError
from leracs.robot.calls import Call
from leracs.robot.context import ExecutionContext, MotionConfig, down_quat, square_yaw
from leracs.robot.markers import MarkerInfo
from leracs.robot.push_hand import PushPose, push_pose
from leracs.robot.registry import ArgSpec, ArgType, Pre, PrimitiveRegistry
from leracs.robot.symbolic import SymbolicState, capacity, is_graspable
from leracs.scene.entities import Entity, State, StateKind
from leracs.scene.footprint import Footprint
from leracs.scene.layout import (
    CASE_WALL_M,
    FUSE_HOLDER_HANDLE_FROM_MARKER_M,
    FUSE_HOLDER_SLOT_FROM_MARKER_M,
    ObjectKind,
)

REGISTRY = PrimitiveRegistry()

MARKER = ArgSpec("marker_id", ArgType.MARKER_ID)
DIRECTION_VECTORS = {
    "forward": np.array([1.0, 0.0]),
    "backward": np.array([-1.0, 0.0]),
    "left": np.array([0.0, 1.0]),
    "right": np.array([0.0, -1.0]),
}


def opposite_direction(direction: str) -> str:
    """The push direction that undoes one in *direction*."""
    vector = DIRECTION_VECTORS[direction]
    return next(d for d, v in DIRECTION_VECTORS.items() if np.allclose(v, -vector))


def _marker_arg(call: Call) -> str:
    value = call.args[0]
    assert isinstance(value, str)
    return value


# ---- shared preconditions ------------------------------------------------------------
def _known(state: SymbolicState, marker_id: str) -> list[str]:
    if state.entity(marker_id) is None:
        known = ", ".join(state.known_markers()) or "none"
        return [f'unknown marker "{marker_id}"; markers in the environment: {known}']
    return []


def _above(state: SymbolicState, marker_id: str, action: str) -> list[str]:
    if state.at != marker_id:
        where = f'marker "{state.at}"' if state.at else "no marker"
        return [f'{action}("{marker_id}") while the gripper is above {where}; move_to_marker("{marker_id}") first']
    return []


def _hands_free(state: SymbolicState, action: str) -> list[str]:
    if state.held is not None:
        held = state.entity(state.held)
        return [f"{action} while holding {held}; place it first"]
    return []


# ---- primitives on one marker ---------------------------------------------------------
#: Preconditions on a known marker (its id and entity), effects on a marker id, and the
#: motion on the stored marker, of a primitive whose argument is a marker.
MarkerPre = Callable[[SymbolicState, str, Entity], list[str]]
MarkerEffect = Callable[[SymbolicState, str], None]
MarkerRun = Callable[[ExecutionContext, MarkerInfo], None]


def _on_known_marker(pre: MarkerPre | None = None) -> Pre:
    """Preconditions of a primitive whose first argument is a marker: the marker is in the
    environment, then *pre* on it."""

    def check(state: SymbolicState, call: Call) -> list[str]:
        marker_id = _marker_arg(call)
        entity = state.entity(marker_id)
        if entity is None:
            return _known(state, marker_id)
        return pre(state, marker_id, entity) if pre is not None else []

    return check


def _on_marker(name: str, pre: MarkerPre | None, effect: MarkerEffect) -> Callable[[MarkerRun], MarkerRun]:
    """Register ``name(marker_id)``: *run* gets the stored marker, and the docstring is the
    line that prompts show."""

    def wrap(run: MarkerRun) -> MarkerRun:
        def run_call(ctx: ExecutionContext, call: Call) -> None:
            run(ctx, ctx.marker(_marker_arg(call)))

        def effect_call(state: SymbolicState, call: Call) -> None:
            effect(state, _marker_arg(call))

        run_call.__doc__ = run.__doc__
        REGISTRY.register(name, args=(MARKER,), preconditions=_on_known_marker(pre), effects=effect_call)(run_call)
        return run

    return wrap


# ---- all_update -----------------------------------------------------------------------
def _all_update_effect(state: SymbolicState, call: Call) -> None:
    state.updated = True


@REGISTRY.register("all_update", effects=_all_update_effect, tags=("setup",))
def all_update(ctx: ExecutionContext, call: Call) -> None:
    """Detect all ArUco markers again and store their world positions;
    later moves use these stored positions."""
    ctx.update_markers()


# ---- init_constraints -----------------------------------------------------------------
def _init_constraints_effect(state: SymbolicState, call: Call) -> None:
    state.constrained = True


@REGISTRY.register("init_constraints", effects=_init_constraints_effect, tags=("setup",))
def init_constraints(ctx: ExecutionContext, call: Call) -> None:
    """Set the workspace limits and keep the gripper upright for the following motions."""
    ctx.robot.workspace = ctx.config.workspace
    ctx.robot.upright = True


# ---- move_camera_state_low ------------------------------------------------------------
def _low_effect(state: SymbolicState, call: Call) -> None:
    state.at = None


@REGISTRY.register("move_camera_state_low", effects=_low_effect)
def move_camera_state_low(ctx: ExecutionContext, call: Call) -> None:
    """Move the wrist camera to the low camera state above the table, looking down."""
    ctx.robot.move_to(Pose.at(*ctx.config.low_camera), approach="lift")
    ctx.at = None


# ---- move_to_marker -------------------------------------------------------------------
def _move_effect(state: SymbolicState, marker_id: str) -> None:
    state.at = marker_id


@_on_marker("move_to_marker", None, _move_effect)
def move_to_marker(ctx: ExecutionContext, info: MarkerInfo) -> None:
    """Move the gripper above the object with this ArUco marker id (a string: "4", "0", ...)."""
    held_height = ctx.markers[ctx.held].height_m if ctx.held in ctx.markers else 0.0
    z = info.top_z_m + ctx.config.hover_m + held_height
    to_grasp = ctx.held is None and not info.is_container
    yaw = _unblocked_grasp_yaw(ctx, info) if to_grasp else _current_yaw(ctx)
    try:
        ctx.robot.move_to(Pose(np.array([info.position_m[0], info.position_m[1], z]), down_quat(yaw)), approach="lift")
    except CollisionError:
        if to_grasp:
            blocked.remember_grasp(ctx.robot, info.marker_id, yaw)
        raise
    ctx.at = info.marker_id


def _unblocked_grasp_yaw(ctx: ExecutionContext, info: MarkerInfo) -> float:
    """The grasp yaw for *info*; a CollisionError that says so where both grasps of it were
    blocked before."""
    yaw = ctx.grasp_yaw(info)
    if blocked.grasp_blocked(ctx.robot, info.marker_id, yaw):
        raise CollisionError(
            f'the arm was blocked before on both ways of grasping the object with marker "{info.marker_id}": '
            "move what stands beside it, or say what to do instead"
        )
    return yaw


def _current_yaw(ctx: ExecutionContext) -> float:
    q = ctx.robot.tcp_pose().quat_wxyz
    # Yaw of the gripper's x axis projected on the table.
    w, x, y, z = (float(v) for v in q)
    x_axis = np.array([1 - 2 * (y * y + z * z), 2 * (x * y + w * z)])
    return float(np.arctan2(x_axis[1], x_axis[0]))


# ---- grasp ----------------------------------------------------------------------------
def _grasp_pre(state: SymbolicState, call: Call) -> list[str]:
    if call.args[0] == "open" and state.held is not None:
        return [f'grasp("open") would drop {state.entity(state.held)}; use place("<marker_id>") to put it down']
    if call.args[0] == "close" and state.previous in ("pick", "grasp_close"):
        return ["two grasps in a row: the gripper is already closed on an object"]
    return []


def _grasp_effect(state: SymbolicState, call: Call) -> None:
    state.gripper_open = call.args[0] == "open"


@REGISTRY.register(
    "grasp",
    args=(ArgSpec("command", ArgType.GRASP_COMMAND),),
    preconditions=_grasp_pre,
    effects=_grasp_effect,
)
def grasp(ctx: ExecutionContext, call: Call) -> None:
    """Open or close the gripper (a string: "open" or "close")."""
    if call.args[0] == "open":
        ctx.robot.open_gripper()
    else:
        ctx.robot.grasp()


# ---- pick -----------------------------------------------------------------------------
def _pick_pre(state: SymbolicState, marker_id: str, entity: Entity) -> list[str]:
    if state.held is not None:
        if state.held == marker_id:
            return [f"two grasps in a row: {state.entity(marker_id)} is already in the hand"]
        return [f"pick while holding {state.entity(state.held)}: place it first (two grasps in a row)"]
    if not is_graspable(entity):
        return [f"{entity} cannot be picked; only blocks, rectangles and the dummy fuse can"]
    above = state.things_on(marker_id)
    if above:
        return [f"{entity} is under {above[0]}; move that first"]
    return _above(state, marker_id, "pick")


def _pick_effect(state: SymbolicState, marker_id: str) -> None:
    state.held = marker_id
    state.gripper_open = False
    state.set_state(marker_id, State.held())


@_on_marker("pick", _pick_pre, _pick_effect)
def pick(ctx: ExecutionContext, info: MarkerInfo) -> None:
    """Lower the open gripper onto the object with this marker id, close it and lift the object."""
    marker_id = info.marker_id
    if ctx.held is not None:
        raise RobotError(f'cannot pick "{marker_id}": the hand holds "{ctx.held}"', reason="hand_full")
    depth = min(ctx.config.grasp_depth_m, 0.5 * info.height_m)
    z_grasp = max(info.top_z_m - depth, 0.012)
    yaw = _unblocked_grasp_yaw(ctx, info)
    ctx.robot.open_gripper()
    try:
        ctx.robot.move_to(ctx.grasp_pose(info, z_grasp))
    except CollisionError:
        blocked.remember_grasp(ctx.robot, marker_id, yaw)
        raise
    held = ctx.robot.grasp(width_m=0.0, force_n=60.0)
    if not held:
        ctx.robot.open_gripper()
        ctx.robot.move_to(ctx.grasp_pose(info, info.top_z_m + ctx.config.hover_m))
        raise RobotError(
            f'grasp failed: nothing between the fingers at marker "{marker_id}"',
            reason="grasp_failed",
        )
    width_problem = _grasp_width_problem(info, ctx.robot.gripper_state().width_m)
    if width_problem:
        ctx.robot.open_gripper()
        ctx.robot.move_to(ctx.grasp_pose(info, info.top_z_m + ctx.config.hover_m))
        raise RobotError(f'grasp failed at marker "{marker_id}": {width_problem}', reason="grasp_failed")
    blocked.forget_grasps(ctx.robot, marker_id)
    ctx.held = marker_id
    ctx.held_offset_m = z_grasp - (info.top_z_m - info.height_m)
    ctx.robot.move_to(ctx.grasp_pose(info, info.top_z_m + ctx.config.hover_m))
    if not ctx.robot.gripper_state().is_grasped:
        ctx.held = None
        raise RobotError(
            f'object "{marker_id}" was not lifted: it slipped out of the gripper',
            reason="grasp_failed",
        )


#: How far the fingers may stop outside the object's footprint sides (m): a grasp on the
#: expected object stops between its narrow side and its diagonal.
GRASP_WIDTH_SLACK_M = 0.012


def _grasp_width_problem(info: MarkerInfo, width_m: float) -> str:
    """Why the fingers' width says they did not close on the object of *info* ('' if fine)."""
    if info.size_m is None:
        return ""
    sx, sy, _ = info.size_m
    low = min(sx, sy) - GRASP_WIDTH_SLACK_M
    high = math.hypot(sx, sy) + GRASP_WIDTH_SLACK_M
    if low <= width_m <= high:
        return ""
    return (
        f"the fingers stopped {width_m * 1000:.0f} mm apart; the object is "
        f"{min(sx, sy) * 1000:.0f}-{max(sx, sy) * 1000:.0f} mm wide"
    )


# ---- place ----------------------------------------------------------------------------
def _place_pre(state: SymbolicState, marker_id: str, target: Entity) -> list[str]:
    if state.held is None:
        return [f'place("{marker_id}") while the hand holds nothing; pick an object first']
    if state.held == marker_id:
        return [f'place("{marker_id}") onto the object that is in the hand']
    room = capacity(target)
    contents = state.things_on(marker_id)
    if room is not None:
        target_state = state.state_of(marker_id)
        if target.kind == "fuse_holder" and (target_state is None or target_state.kind is not StateKind.OPEN):
            return [f'{target} is closed; opendrawer("{marker_id}") first']
        if len(contents) >= room:
            return [f"{target} is full ({room} object{'s' if room > 1 else ''})"]
    elif contents:
        return [f"{target} already has {contents[0]} on top"]
    return _above(state, marker_id, "place")


def _place_effect(state: SymbolicState, marker_id: str) -> None:
    target = state.entity(marker_id)
    assert target is not None and state.held is not None
    inside = capacity(target) is not None
    state.set_state(state.held, State.inside(target) if inside else State.on(target))
    state.held = None
    state.gripper_open = True


@_on_marker("place", _place_pre, _place_effect)
def place(ctx: ExecutionContext, target: MarkerInfo) -> None:
    """Lower the held object onto or into the object with this marker id and open the gripper."""
    marker_id = target.marker_id
    if ctx.held is None:
        raise RobotError(f'cannot place on "{marker_id}": the hand is empty', reason="hand_empty")
    held = ctx.markers[ctx.held]
    xy, bottom_z, yaw = _placement(ctx, target)
    slotted = target.is_container and target.kind is not ObjectKind.FUSE_HOLDER
    if slotted:  # not the slot a move was blocked at before (leracs.robot.blocked)
        others = [m for m in ctx.case_contents.get(marker_id, []) if m != ctx.held]
        xy = blocked.avoid(ctx.robot, target, xy, other_free=not others)
    quat = down_quat(yaw)
    z_release = bottom_z + ctx.config.release_gap_m + ctx.held_offset_m
    hover_z = max(ctx.robot.tcp_pose().position_m[2], z_release + 0.05)
    try:
        ctx.robot.move_to(Pose(np.array([xy[0], xy[1], hover_z]), quat))
        ctx.robot.move_to(Pose(np.array([xy[0], xy[1], z_release]), quat))
    except CollisionError:
        if slotted:
            blocked.remember(ctx.robot, marker_id, xy)
        raise
    if slotted:
        blocked.forget(ctx.robot, marker_id)
    ctx.robot.open_gripper(width_m=ctx.config.release_width_m)
    ctx.robot.move_to(Pose(np.array([xy[0], xy[1], hover_z]), quat))
    ctx.markers[held.marker_id] = held.moved_to(np.array([xy[0], xy[1], bottom_z + held.height_m]))
    if target.is_container:
        ctx.case_contents.setdefault(marker_id, []).append(held.marker_id)
    ctx.held = None


def _placement(ctx: ExecutionContext, target: MarkerInfo) -> tuple[np.ndarray, float, float]:
    """Where the held object goes on or in *target*: centre (x, y), the height of its
    bottom, and the hand's yaw (m, m, rad)."""
    c, s = math.cos(target.yaw_rad), math.sin(target.yaw_rad)
    along_x = np.array([c, s])
    if target.kind is ObjectKind.FUSE_HOLDER:
        dx, _, dz = FUSE_HOLDER_SLOT_FROM_MARKER_M
        # Fingers along the drawer's long (x) side of the compartment.
        return target.position_m[:2] + dx * along_x, float(target.position_m[2]) + dz, target.yaw_rad + math.pi / 2
    if target.is_container:
        inside = ctx.case_contents.get(target.marker_id, [])
        taken = [ctx.markers[m] for m in inside if m != ctx.held and m in ctx.markers]
        held = ctx.markers.get(ctx.held) if ctx.held is not None else None
        xy = case_slot_xy(target, taken, held, ctx.config)
        return xy, float(target.position_m[2]), square_yaw(target.yaw_rad)
    return target.position_m[:2].copy(), target.top_z_m, _current_yaw(ctx)


#: Least gap (m) between an object put into a case and the one already there.
CASE_SLOT_GAP_M = 0.006


def case_slot_xy(
    case: MarkerInfo, contents: Sequence[MarkerInfo], held: MarkerInfo | None = None, config: MotionConfig | None = None
) -> np.ndarray:
    """Where an object goes into a case (x, y; m): a case takes two side by side along its x
    axis (fingers along its y). The first goes to one slot; the next to the other side of
    what is there, at its slot or further where that object stands off its own slot (one
    put there by a person), but inside the case's walls."""
    cfg = config or MotionConfig()
    c, s = math.cos(case.yaw_rad), math.sin(case.yaw_rad)
    along_x = np.array([c, s])
    if not contents:
        return np.asarray(case.position_m[:2] - cfg.case_slot_offset_m * along_x)
    first = contents[0]
    u = float((first.position_m[:2] - case.position_m[:2]) @ along_x)
    side = -1.0 if u > 0 else 1.0
    held_half = 0.5 * float((held.size_m if held is not None and held.size_m else (0.045, 0.045))[0])
    # How far what is there reaches along the case's x axis (it may be turned in the case).
    first_half = half_extent_along(first.size_m or (0.045, 0.045), first.yaw_rad, along_x)
    clear = u + side * (first_half + held_half + CASE_SLOT_GAP_M)
    inner = 0.5 * float((case.size_m or (0.15, 0.15))[0]) - CASE_WALL_M - held_half
    offset = min(max(cfg.case_slot_offset_m, side * clear), inner)
    return np.asarray(case.position_m[:2] + side * offset * along_x)


# ---- push -----------------------------------------------------------------------------
def _push_pre(state: SymbolicState, marker_id: str, entity: Entity) -> list[str]:
    issues = _hands_free(state, "push")
    if issues:
        return issues
    current = state.state_of(marker_id)
    if (
        current is None
        or current.kind is not StateKind.ON_SOMETHING
        or current.target is None
        or current.target.name != "table"
    ):
        return [f"{entity} can only be pushed while it stands on the table (it is {current})"]
    if not is_graspable(entity):
        return [f"{entity} cannot be pushed; only blocks and rectangles can"]
    return _above(state, marker_id, "push")


#: A push's end is looked at again and corrected while it is further than this (m) along
#: x or y from where the push means to put the object, at most PUSH_CORRECTIONS times.
#: Chosen, not tuned on any trial: a push lands within 3-5 mm in simulation (DESIGN.md),
#: so a smaller tolerance would chase the push's own scatter.
PUSH_END_TOLERANCE_M = 0.008
PUSH_CORRECTIONS = 2
#: Room (m) kept around the fingers where a correction goes down beside other objects.
HAND_CLEARANCE_M = 0.03


@REGISTRY.register(
    "push", args=(MARKER, ArgSpec("direction", ArgType.DIRECTIONS)), preconditions=_on_known_marker(_push_pre)
)
def push(ctx: ExecutionContext, call: Call) -> None:
    """Push the object with this marker id 5 cm in a direction ("forward", "backward", "left", "right")
    or once per direction in a list such as ["right", "right"]."""
    marker_id = _marker_arg(call)
    directions = call.args[1]
    assert isinstance(directions, tuple)
    ctx.robot.grasp(width_m=0.0)
    info = ctx.marker(marker_id)
    goal_xy = info.position_m[:2].copy()
    # Each step after the first starts from a fresh look, not from where the last should
    # have left the object: a turned block slides and turns as it goes.
    for k, direction in enumerate(directions):
        d = DIRECTION_VECTORS[direction]
        goal_xy = goal_xy + d * ctx.config.push_step_m
        if k:
            info = _look_at(ctx, marker_id)
        _push_once(ctx, marker_id, info, d, float((goal_xy - info.position_m[:2]) @ d))
    for _ in range(PUSH_CORRECTIONS):
        info = _look_at(ctx, marker_id)
        off = goal_xy - info.position_m[:2]
        axis = int(np.argmax(np.abs(off)))
        if abs(off[axis]) <= PUSH_END_TOLERANCE_M:
            break
        d = np.zeros(2)
        d[axis] = math.copysign(1.0, off[axis])
        if not _room_to_push_from(ctx, info, d):
            break
        _push_once(ctx, marker_id, info, d, abs(float(off[axis])))
    # Where the push means the object to be: the executor's check looks and compares.
    goal = ctx.marker(marker_id).position_m.copy()
    goal[:2] = goal_xy
    ctx.markers[marker_id] = ctx.marker(marker_id).moved_to(goal)
    ctx.at = marker_id


def _look_at(ctx: ExecutionContext, marker_id: str) -> MarkerInfo:
    """The marker as a fresh look sees it (as stored where the look misses it)."""
    ctx.update_markers()
    return ctx.marker(marker_id)


def _push_once(ctx: ExecutionContext, marker_id: str, info: MarkerInfo, d: np.ndarray, distance_m: float) -> None:
    """Push the object of *info* *distance_m* along the unit direction *d* (x, y); the
    stored marker moves by that much (a prediction until the next look)."""
    cfg = ctx.config
    distance_m = min(max(distance_m, 0.0), 2.0 * cfg.push_step_m)
    if distance_m <= 0.0:
        return
    centre = info.position_m[:2]
    z = min(cfg.push_height_m, 0.5 * info.height_m) + float(info.top_z_m - info.height_m)
    yaw, start, end, _ = _push_pose(ctx, info, d, distance_m)
    quat = down_quat(yaw)
    ctx.robot.move_to(Pose(np.array([start[0], start[1], info.top_z_m + 0.05]), quat), approach="lift")
    ctx.robot.move_to(Pose(np.array([start[0], start[1], z]), quat))
    ctx.robot.move_to(Pose(np.array([end[0], end[1], z]), quat), speed=0.3)
    back = end - d * 0.02
    ctx.robot.move_to(Pose(np.array([back[0], back[1], z]), quat))
    ctx.robot.move_to(Pose(np.array([back[0], back[1], info.top_z_m + 0.05]), quat))
    moved = info.position_m.copy()
    moved[:2] = centre + d * distance_m
    ctx.markers[marker_id] = info.moved_to(moved)


def _push_pose(
    ctx: ExecutionContext, info: MarkerInfo, d: np.ndarray, distance_m: float
) -> PushPose:
    """The hand's yaw, and where the closed fingers go down and stop, to push the object of
    *info* *distance_m* along *d* among the other stored objects (:func:`push_pose`)."""
    half = half_extent_along(info.size_m or (0.045, 0.045), info.yaw_rad, d)
    others = [_footprint(o) for o in ctx.markers.values() if o.marker_id != info.marker_id]
    return push_pose(np.asarray(info.position_m[:2], float), half, d, distance_m, ctx.config, others)


def _footprint(info: MarkerInfo) -> Footprint:
    """What a stored object covers and how high it reaches (a container: its walls)."""
    sx, sy = (info.size_m or (0.045, 0.045))[:2]
    height = float(info.height_m) if info.is_container else float(info.top_z_m)
    return Footprint.box(info.position_m[:2], (sx / 2, sy / 2), info.yaw_rad, max(height, 0.0))


def _room_to_push_from(ctx: ExecutionContext, info: MarkerInfo, d: np.ndarray) -> bool:
    """Whether no other stored object stands where the fingers go down to push along *d*
    (a correction goes a way the plan did not check)."""
    start = _push_pose(ctx, info, d, ctx.config.push_step_m).start_m
    for other in ctx.markers.values():
        if other.marker_id == info.marker_id:
            continue
        reach = 0.5 * math.hypot(*(other.size_m or (0.045, 0.045))[:2]) + HAND_CLEARANCE_M
        if float(np.linalg.norm(other.position_m[:2] - start)) < reach:
            return False
    return True


def half_extent_along(size_m: Sequence[float], yaw_rad: float, direction: np.ndarray) -> float:
    """How far a footprint of *size_m* (x, y, ...) turned by *yaw_rad* reaches from its
    centre along *direction* (m): a turned block reaches further than half its side, up to
    its half diagonal."""
    sx, sy = float(size_m[0]), float(size_m[1])
    c, s = math.cos(yaw_rad), math.sin(yaw_rad)
    along_x = abs(float(direction[0] * c + direction[1] * s))
    along_y = abs(float(-direction[0] * s + direction[1] * c))
    return 0.5 * (sx * along_x + sy * along_y)


# ---- opendrawer -----------------------------------------------------------------------
def _open_pre(state: SymbolicState, marker_id: str, entity: Entity) -> list[str]:
    issues = _hands_free(state, "opendrawer")
    if issues:
        return issues
    if entity.kind != "fuse_holder":
        return [f"{entity} is not a drawer; opendrawer() opens fuse holders"]
    return _above(state, marker_id, "opendrawer")


def _open_effect(state: SymbolicState, marker_id: str) -> None:
    state.set_state(marker_id, State(kind=StateKind.OPEN))


@_on_marker("opendrawer", _open_pre, _open_effect)
def opendrawer(ctx: ExecutionContext, info: MarkerInfo) -> None:
    """Pull open the fuse holder (drawer) with this marker id."""
    marker_id = info.marker_id
    c, s = math.cos(info.yaw_rad), math.sin(info.yaw_rad)
    dx, _, dz = FUSE_HOLDER_HANDLE_FROM_MARKER_M
    handle = info.position_m + np.array([dx * c, dx * s, dz])
    # Fingers across the handle bar (along the drawer's x), opened just enough to straddle it.
    quat = down_quat(info.yaw_rad + math.pi / 2)
    ctx.robot.move_to(Pose(handle + np.array([0, 0, 0.08]), quat), approach="lift")
    ctx.robot.open_gripper(width_m=ctx.config.handle_open_width_m)
    ctx.robot.move_to(Pose(handle, quat))
    if not ctx.robot.grasp(width_m=0.0, force_n=60.0):
        ctx.robot.open_gripper(width_m=ctx.config.handle_open_width_m)
        ctx.robot.move_to(Pose(handle + np.array([0, 0, 0.08]), quat))
        raise RobotError(f'cannot grip the handle of fuse holder "{marker_id}"', reason="grasp_failed")
    pull = ctx.config.drawer_pull_m * np.array([-c, -s, 0.0])
    ctx.robot.move_to(Pose(handle + pull, quat), speed=0.3)
    ctx.robot.open_gripper(width_m=ctx.config.handle_open_width_m)
    ctx.robot.move_to(Pose(handle + pull + np.array([0, 0, 0.08]), quat))
    ctx.markers[marker_id] = info.moved_to(info.position_m + pull)
    ctx.at = marker_id


# ---- hand_over ------------------------------------------------------------------------
def _hand_over_pre(state: SymbolicState, call: Call) -> list[str]:
    if state.held is None:
        return ["hand_over() while the hand holds nothing; pick the object first"]
    return []


@REGISTRY.register("hand_over", preconditions=_hand_over_pre, effects=_low_effect)
def hand_over(ctx: ExecutionContext, call: Call) -> None:
    """Hold the object in the hand out towards the user at the hand-over pose."""
    ctx.robot.move_to(Pose.at(*ctx.config.hand_over, quat_wxyz=ctx.robot.tcp_pose().quat_wxyz), approach="lift")
    ctx.at = None

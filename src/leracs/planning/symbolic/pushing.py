"""Pushes of a grounded goal on the 5 cm lattice among the predicted footprints.

To push X where Y stood, Y leaves first: into a case with room (or onto a free object),
or, when Y is itself pushed later (a swap), pushed aside (:func:`destinations`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from leracs.planning import forward
from leracs.planning.goal import (
    PUSH_LITERALS,
    AtPositionOf,
    Beside,
    GoalLiteral,
    HandOver,
    Hold,
    Inside,
    OnTop,
    Push,
    PushLiteral,
    PushToward,
)
from leracs.planning.symbolic import geometry, wording
from leracs.planning.symbolic.facts import distance_between, push_call, state_target
from leracs.planning.symbolic.grounding import ASIDE_PUSHES
from leracs.planning.symbolic.references import describe_id
from leracs.robot.calls import Call
from leracs.robot.markers import MarkerMap
from leracs.robot.primitives import DIRECTION_VECTORS, half_extent_along
from leracs.robot.symbolic import capacity
from leracs.scene.entities import StateKind
from leracs.scene.environment import Environment

if TYPE_CHECKING:
    pass


# ---- pushes ---------------------------------------------------------------------------------
@dataclass
class PushContext:
    initial: MarkerMap
    environment: Environment
    #: Pinned spots of targets (x, y in m) that override where their markers are now.
    spots: dict[str, tuple[float, float]] = field(default_factory=dict)
    reason: str = ""
    notes: list[str] = field(default_factory=list)
    #: The push that found no way: (object, start (2,), goal (2,), world then).
    blocked: tuple[str, np.ndarray, np.ndarray, forward.PredictedWorld] | None = None

    def spot(self, target: str) -> np.ndarray | None:
        """Where *target* stood when the goal was planned first (x, y in m), if known."""
        if target in self.spots:
            return np.asarray(self.spots[target], dtype=float)
        return self.initial[target].position_m[:2] if target in self.initial else None


def plan_pushes(
    literals: Sequence[PushLiteral], k: int, world: forward.PredictedWorld, ctx: PushContext, aside: bool = True
) -> list[Call] | None:
    """Calls for the push literals from index *k* on, or None (``ctx.reason`` says why)."""
    if k == len(literals):
        return []
    lit = literals[k]
    x = lit.object[0]
    env = ctx.environment
    if x not in world.markers:
        ctx.reason = f"I do not know where {describe_id(x, env)} is (its marker was not seen)"
        return None
    if not world.on_table(x):
        ctx.reason = f"I can only push {describe_id(x, env)} while it stands on the table"
        return None
    info = world.markers[x]
    start = info.position_m[:2]
    space = geometry.PushSpace(info, start, world.obstacles(exclude=[x]))
    directions: tuple[str, ...] | None
    if isinstance(lit, Beside):
        y = lit.target[0]
        if y not in world.markers or world.column_base(y) is None:
            ctx.reason = f"I do not know where {describe_id(y, env)} is (its marker was not seen)"
            return None
        path = _beside_path(space, world, x, y, lit.side)
        if path is None:
            side = wording.SIDE_WORDS.get(lit.side or "", "next to")
            ctx.reason = f"I found no free way to push {describe_id(x, env)} {side} {describe_id(y, env)}"
            return None
        directions = path.directions
    elif isinstance(lit, Push):
        directions = tuple(lit.directions) if space.walk(lit.directions) else None
        if directions is None:
            ctx.reason = (
                f"pushing {describe_id(x, env)} {wording.pushes_in_words(lit.directions)} would hit "
                "something or leave the table area I can reach"
            )
            return None
    else:
        y = lit.target[0]
        spot = ctx.spot(y)
        if spot is None:
            ctx.reason = f"I do not know where {describe_id(y, env)} is (its marker was not seen)"
            return None
        goal_xy = spot
        if isinstance(lit, PushToward):
            goal_xy = start + lit.fraction * (goal_xy - start)
        else:
            blockers = _occupants(world, x, goal_xy)
            if blockers:
                return _make_way(literals, k, world, ctx, blockers, aside)
        path = space.search(goal_xy)
        if path is None and isinstance(lit, PushToward):
            # "halfway": the reachable spot nearest the wanted one, if it gets closer at all
            options = space.reachable(geometry.ASIDE_SEARCH_PUSHES)
            near = min(options, key=lambda p: float(np.linalg.norm(p.end_m - goal_xy)), default=None)
            if near is not None and np.linalg.norm(near.end_m - goal_xy) < np.linalg.norm(start - goal_xy):
                path = near
        if path is None:
            ctx.reason = (
                f"I found no free way to push {describe_id(x, env)} to where {describe_id(y, env)} stood"
            )
            ctx.blocked = (x, start, goal_xy, world)
            return None
        directions = path.directions
    after = world.copy()
    calls = push_call(x, directions) if directions else []
    for call in calls:
        after.apply(call)
    rest = plan_pushes(literals, k + 1, after, ctx)
    return None if rest is None else calls + rest


#: How many spots beside the target are searched for a push path.
BESIDE_SPOTS = 8


def _beside_path(
    space: geometry.PushSpace, world: forward.PredictedWorld, x: str, y: str, side: str | None
) -> geometry.PushPath | None:
    """The fewest pushes that leave *x* next to *y* (on *side*, or any side): a lattice spot
    whose footprint clears *y*'s by the push margin, less than one push further away, and
    within half a push of *y*'s centre line on that side."""
    base = world.column_base(y)
    assert base is not None
    target = world.footprints().get(base) or forward.footprint_of(world.markers[y])
    spots: list[tuple[int, np.ndarray]] = []
    half = geometry.PUSH_STEP_M / 2
    for name in [side] if side else list(DIRECTION_VECTORS):
        d = DIRECTION_VECTORS[name]
        c, s = abs(math.cos(target.yaw_rad)), abs(math.sin(target.yaw_rad))
        reach = target.half_m[0] * (c * abs(d[0]) + s * abs(d[1])) + target.half_m[1] * (s * abs(d[0]) + c * abs(d[1]))
        size = (2 * space.half_m[0], 2 * space.half_m[1])
        near = reach + half_extent_along(size, space.mover.yaw_rad, d) + geometry.PUSH_MARGIN_M + 1e-6
        for i in range(-12, 13):
            for j in range(-12, 13):
                xy = space.xy((i, j))
                rel = xy - target.centre_m
                along, across = float(rel @ d), abs(float(rel[0] * d[1] - rel[1] * d[0]))
                if near <= along < near + geometry.PUSH_STEP_M and across <= half + 1e-9:
                    spots.append((abs(i) + abs(j), xy))
    spots.sort(key=lambda item: item[0])
    for _, xy in spots[:BESIDE_SPOTS]:
        path = space.search(xy)
        if path is not None:
            return path
    return None


def _occupants(world: forward.PredictedWorld, mover: str, spot_xy: np.ndarray) -> list[str]:
    """Objects on the table whose footprint would touch *mover* standing at *spot_xy*."""
    radius = forward.footprint_radius_m(world.markers[mover])
    out = []
    for key, info in world.markers.items():
        if key == mover or not world.on_table(key):
            continue
        if forward.footprint_of(info).distance_m(spot_xy) < radius:
            out.append(key)
    return out


def _make_way(
    literals: Sequence[PushLiteral],
    k: int,
    world: forward.PredictedWorld,
    ctx: PushContext,
    blockers: list[str],
    aside: bool,
) -> list[Call] | None:
    """Push the one blocker aside (it is pushed again later, e.g. a swap), then go on."""
    env = ctx.environment
    later = {lit.object[0] for lit in literals[k + 1:]}
    if len(blockers) != 1 or blockers[0] not in later or not aside:
        names = " and ".join(describe_id(b, env) for b in blockers)
        ctx.reason = f"{names} stands where I should push {describe_id(literals[k].object[0], env)}"
        return None
    b = blockers[0]
    known = ctx.spot(b)
    spot = known if known is not None else world.markers[b].position_m[:2]
    info = world.markers[b]
    space = geometry.PushSpace(info, info.position_m[:2], world.obstacles(exclude=[b]))
    options = space.reachable(ASIDE_PUSHES)
    options.sort(key=lambda p: (len(p.directions), -float(np.linalg.norm(p.end_m - spot))))
    for option in options:
        moved = world.copy()
        calls = push_call(b, option.directions)
        for call in calls:
            moved.apply(call)
        if _occupants(moved, literals[k].object[0], spot):
            continue
        rest = plan_pushes(literals, k, moved, ctx, aside=False)
        if rest is not None:
            ctx.notes.append(f"I first push {describe_id(b, env)} aside to make room")
            return calls + rest
    ctx.reason = f"I found no way to push {describe_id(b, env)} aside and back"
    return None


def removals(literals: list[GoalLiteral]) -> list[tuple[str, str]]:
    """(target, mover) pairs where the target must leave its spot before the mover comes."""
    pushes = [lit for lit in literals if isinstance(lit, PUSH_LITERALS)]
    moved_symbolically = {lit.object[0] for lit in literals if isinstance(lit, Inside | OnTop | HandOver | Hold)}
    out = []
    for index, lit in enumerate(pushes):
        if not isinstance(lit, AtPositionOf):
            continue
        y = lit.target[0]
        pushed = {p.object[0] for p in pushes[:index]} | {p.object[0] for p in pushes[index + 1:]}
        if y in moved_symbolically or y in pushed:
            continue
        out.append((y, lit.object[0]))
    return out


def destinations(
    y: str, literals: list[GoalLiteral], environment: Environment, markers: MarkerMap
) -> list[GoalLiteral]:
    """Where *y* can go out of the way: cases with room (nearest first), then free objects."""
    load: dict[str, int] = {}
    for lit in literals:
        if isinstance(lit, Inside):
            load[lit.container[0]] = load.get(lit.container[0], 0) + 1
    involved = {m for lit in literals for ids in lit.slots().values() for m in ids}
    boxes: list[tuple[float, GoalLiteral]] = []
    tops: list[tuple[float, GoalLiteral]] = []
    for entity in environment.objects:
        m = entity.marker_id
        if m is None or m == y or m not in markers:
            continue
        room = capacity(entity)
        taken = sum(1 for o in environment.objects if state_target(environment, o.marker_id or "") == m)
        if room is not None and entity.kind == "case":
            if taken + load.get(m, 0) < room:
                boxes.append((distance_between(markers, y, m), Inside(object=[y], container=[m])))
        elif room is None and m not in involved and taken == 0 and state_target(environment, m) is None:
            state = environment.state_of(entity)
            if state is not None and state.kind is StateKind.ON_SOMETHING and entity.kind in ("cube", "block"):
                tops.append((distance_between(markers, y, m), OnTop(object=[y], support=[m])))
    boxes.sort(key=lambda item: item[0])
    tops.sort(key=lambda item: item[0])
    return [lit for _, lit in boxes] + [lit for _, lit in tops]



"""The ``symbolic`` planner: instruction -> goal -> PDDL plan + pushes -> verified TaskPlan.

1. :func:`~leracs.planning.offline.language.interpret` reads the instruction into a
   :class:`Goal` (or questions).
2. Choices ("one of the blocks", "two towers") are grounded: every combination is scored
   by a cheap estimate (fewest moves, shortest carries, matching colours, a cube on a
   rectangle) and tried best first. Objects whose marker the robot does not see are left
   out; a goal that needs one asks the user where it is.
3. The symbolic part (into cases, onto objects, open drawers, hand over) is solved by
   pyperplan over the objects the goal involves (:mod:`pddl`); pushes are laid out on the
   5 cm lattice among the predicted footprints (:mod:`geometry`). To push X where Y stood,
   Y leaves first: into a case with room (or onto a free object), or, when Y is itself
   pushed later (a swap), pushed aside.
4. Every pick and place is checked for room to lower the hand (:mod:`hand`); where a tall
   neighbour is in the way, the plan is made again (:mod:`repair`).
5. The calls follow the thesis's pattern (``all_update()``, ``init_constraints()``,
   ``move_to_marker``, ``grasp("open")``, ``pick``, ``move_to_marker``, ``place`` ...,
   ``move_camera_state_low()``; a hand-over ends with ``hand_over()``) and are checked
   with the primitive registry's :func:`~leracs.robot.dryrun.dry_run`, whose final state
   is the plan's ``environment_after``.

:class:`SymbolicPlanner` remembers each plan's goal, so that ``revise`` reads feedback as
a change to it (:mod:`feedback`).
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from leracs.errors import LeracsError
from leracs.planning.offline import feedback as plan_feedback
from leracs.planning.offline import geometry, hand, pddl, wording
from leracs.planning.offline.facts import distance_between, hidden_ids, push_call, state_target
from leracs.planning.offline.goals import (
    PUSH_LITERALS,
    TERMINAL_LITERALS,
    AtPositionOf,
    Beside,
    DrawerOpen,
    Goal,
    GoalLiteral,
    HandOver,
    Hold,
    Inside,
    OnTable,
    OnTop,
    Push,
    PushLiteral,
    PushToward,
    goal_problems,
)
from leracs.planning.offline.language import Understanding, interpret
from leracs.planning.offline.references import describe, describe_id
from leracs.planning.offline.repair import MAX_REPAIRS, PlanHints, Repair
from leracs.planning.plan import TaskCohesion, TaskPlan
from leracs.robot.calls import Call
from leracs.robot.context import MotionConfig
from leracs.robot.dryrun import dry_run
from leracs.robot.markers import MarkerMap
from leracs.robot.primitives import DIRECTION_VECTORS, REGISTRY
from leracs.robot.symbolic import capacity
from leracs.scene.entities import StateKind
from leracs.scene.environment import Environment

if TYPE_CHECKING:
    from leracs.planning.registry import PlannerOptions


class OfflinePlanError(LeracsError):
    """No plan reaches the goal; the message says why, in words for the user."""


class UnseenMarkerError(OfflinePlanError):
    """The goal needs an object whose marker the robot does not see; the message asks the user."""


def unseen_question(marker_id: str, environment: Environment) -> str:
    entity = environment.by_marker(marker_id)
    what = f" ({describe(entity)})" if entity is not None else ""
    return f"I cannot see marker {marker_id}{what}; move it into view or tell me where it is"


HEAD = (Call("all_update"), Call("init_constraints"))
LOW = Call("move_camera_state_low")
#: Where the hand-over pose is on the table plane (m), for choosing the nearest object.
HAND_OVER_XY_M = np.array(MotionConfig().hand_over[:2])
#: At most this many groundings of a goal's choices are planned before giving up.
MAX_GROUNDINGS = 12
#: The cheapest this many groundings of each literal are combined (12: every way to pair
#: four blocks into two towers)...
OPTIONS_PER_LITERAL = 12
#: ... and at most this many combinations looked at.
MAX_COMBINATIONS = 20000
#: At most this many ways of moving things out of the way are tried per grounding.
MAX_MAKE_WAY = 3
#: At most this many more objects are moved out of a push's way (into cases) when it is blocked.
MAX_BLOCKERS = 2
#: How far an object may be pushed aside to make way (pushes).
ASIDE_PUSHES = 4


@dataclass
class PlanResult:
    """Calls that reach a grounded goal, with notes on the choices made."""

    calls: list[Call]
    literals: list[GoalLiteral]
    notes: list[str] = field(default_factory=list)
    make_way: list[GoalLiteral] = field(default_factory=list)


# ---- grounding -----------------------------------------------------------------------------
def _height(marker_id: str, environment: Environment, markers: MarkerMap | None) -> float:
    """How tall the object is (m): from the marker map, else by kind (for tower choices)."""
    if markers is not None and marker_id in markers:
        return markers[marker_id].height_m
    entity = environment.by_marker(marker_id)
    return 0.09 if entity is not None and entity.kind == "rectangle" else 0.045


def _top_heavy(literal: GoalLiteral, environment: Environment, markers: MarkerMap | None) -> float:
    """A small cost for stacking onto a shorter object (0.25) or one as tall (0.1): towers
    are built as the thesis's, a cube on a rectangle."""
    if not isinstance(literal, OnTop):
        return 0.0
    top, base = _height(literal.object[0], environment, markers), _height(literal.support[0], environment, markers)
    if top > base + 1e-6:
        return 0.25
    return 0.1 if abs(top - base) <= 1e-6 else 0.0


def _literal_cost(literal: GoalLiteral, environment: Environment, markers: MarkerMap | None) -> float:
    """A cheap estimate of the work a grounded literal takes (moves + metres)."""
    if isinstance(literal, Inside | OnTop):
        x = literal.object[0]
        y = literal.container[0] if isinstance(literal, Inside) else literal.support[0]
        if state_target(environment, x) == y:
            return 0.0
        a, b = environment.by_marker(x), environment.by_marker(y)
        colour = 0.3 if a is not None and b is not None and a.colour != b.colour else 0.0
        blocked = 0.5 * sum(
            1
            for o in environment.objects
            if o.marker_id not in (x, y) and state_target(environment, o.marker_id or "") in (x, y)
        )
        return 1.0 + distance_between(markers, x, y) + colour + blocked + _top_heavy(literal, environment, markers)
    if isinstance(literal, Beside):
        return 2.0 + distance_between(markers, literal.object[0], literal.target[0])
    if isinstance(literal, HandOver | Hold):
        x = literal.object[0]
        if markers is not None and x in markers:
            return 1.0 + float(np.linalg.norm(markers[x].position_m[:2] - HAND_OVER_XY_M))
        return 1.0
    if isinstance(literal, AtPositionOf | PushToward):
        return 2.0 + distance_between(markers, literal.object[0], literal.target[0])
    if isinstance(literal, DrawerOpen):
        holder = environment.by_marker(literal.holder[0])
        state = environment.state_of(holder) if holder is not None else None
        return 0.0 if state is not None and state.kind is StateKind.OPEN else 1.0
    return 1.0


def _single(literal: GoalLiteral, choice: dict[str, str]) -> GoalLiteral:
    return literal.model_copy(update={name: [choice[name]] for name in choice})


def groundings(
    goal: Goal, environment: Environment, markers: MarkerMap | None, hidden: frozenset[str] = frozenset()
) -> list[list[GoalLiteral]]:
    """Every way to fix the goal's choices, cheapest first (at most a few hundred tried);
    objects in *hidden* (no marker seen) are left out, and a literal that needs one raises
    :class:`UnseenMarkerError`."""
    per_literal: list[list[GoalLiteral]] = []
    for literal in goal.literals:
        slots = literal.slots()
        names = list(slots)
        options: list[tuple[float, GoalLiteral]] = []
        unseen: list[str] = []
        for values in itertools.product(*(slots[n] for n in names)):
            if len(set(values)) < len(values):
                continue  # "one of the blocks on the other block": not the same one
            if hidden & set(values):
                unseen += [v for v in values if v in hidden and v not in unseen]
                continue
            single = _single(literal, dict(zip(names, values, strict=True)))
            options.append((_literal_cost(single, environment, markers), single))
        options.sort(key=lambda item: item[0])
        if not options and unseen:
            raise UnseenMarkerError(unseen_question(unseen[0], environment))
        if not options:
            return []
        per_literal.append([lit for _, lit in options[:OPTIONS_PER_LITERAL]])
    chosen_twice = [len(per_literal[k]) > 1 for k in range(len(per_literal))]
    scored: list[tuple[float, int, list[GoalLiteral]]] = []
    for index, combo in enumerate(itertools.product(*per_literal)):
        if index >= MAX_COMBINATIONS:
            break
        chosen = list(combo)
        if any(chosen_twice[k] and chosen[k] in chosen[:k] for k in range(len(chosen))):
            continue  # two choices ("two towers") grounded the same way
        if not _consistent(chosen, goal, environment):
            continue
        cost = sum(_literal_cost(lit, environment, markers) for lit in chosen)
        scored.append((cost, index, chosen))
        if len(scored) >= 512:
            break
    scored.sort(key=lambda item: (item[0], item[1]))
    return [combo for _, _, combo in scored]


def _consistent(literals: list[GoalLiteral], goal: Goal, environment: Environment) -> bool:
    where: dict[str, str] = {}
    load: dict[str, int] = {}
    carried: set[str] = set()
    for lit in literals:
        if isinstance(lit, Inside):
            x, c = lit.object[0], lit.container[0]
            if where.get(x, c) != c:
                return False
            where[x] = c
            load[c] = load.get(c, 0) + 1
        if isinstance(lit, OnTop):
            x, y = lit.object[0], lit.support[0]
            if where.get(x, y) != y:
                return False
            if y in carried and where.get(x) != y:
                return False  # one object on top of another, not two
            where[x] = y
            carried.add(y)
    for container, count in load.items():
        entity = environment.by_marker(container)
        if entity is None or count > (capacity(entity) or 0):
            return False
    bases = {x: _tower_base(x, where) for x in where}
    if any(base is None for base in bases.values()):
        return False  # a tower standing on itself
    for group in goal.separate:
        boxes = [where[m] for m in group if m in where and _is_container(where[m], environment)]
        if len(set(boxes)) < len(boxes):
            return False
        towers = [bases[m] for m in group if m in where and not _is_container(where[m], environment)]
        if len(set(towers)) < len(towers):
            return False
    movers = [lit.object[0] for lit in literals if isinstance(lit, AtPositionOf)]
    targets = [lit.target[0] for lit in literals if isinstance(lit, AtPositionOf)]
    return len(set(movers)) == len(movers) and len(set(targets)) == len(targets)


def _is_container(marker_id: str, environment: Environment) -> bool:
    entity = environment.by_marker(marker_id)
    return entity is not None and capacity(entity) is not None


def _tower_base(marker_id: str, where: dict[str, str]) -> str | None:
    """The object at the bottom of the tower *marker_id* ends in (None for a cycle)."""
    seen = {marker_id}
    key = where.get(marker_id)
    while key is not None and key in where:
        if key in seen:
            return None
        seen.add(key)
        key = where[key]
    return key


# ---- the symbolic part ---------------------------------------------------------------------
def _atoms(literals: Sequence[GoalLiteral]) -> list[pddl.Atom]:
    out: list[pddl.Atom] = []
    for lit in literals:
        if isinstance(lit, Inside):
            out.append(pddl.Atom("inside", (lit.object[0], lit.container[0])))
        elif isinstance(lit, OnTop):
            out.append(pddl.Atom("on", (lit.object[0], lit.support[0])))
        elif isinstance(lit, OnTable):
            out.append(pddl.Atom("on_table", (lit.object[0],)))
        elif isinstance(lit, DrawerOpen):
            out.append(pddl.Atom("open", (lit.holder[0],)))
        elif isinstance(lit, HandOver):
            out.append(pddl.Atom("handed", (lit.object[0],)))
        elif isinstance(lit, Hold):
            out.append(pddl.Atom("holding", (lit.object[0],)))
        elif isinstance(lit, PUSH_LITERALS):
            x = lit.object[0]
            out += [pddl.Atom("on_table", (x,)), pddl.Atom("clear", (x,))]
    return list(dict.fromkeys(out))


def _calls(steps: Sequence[pddl.Step]) -> list[Call]:
    """The thesis's primitive pattern for each symbolic action."""
    out: list[Call] = []
    for step in steps:
        if step.name == "pick":
            x = step.args[0]
            out += [Call("move_to_marker", (x,)), Call("grasp", ("open",)), Call("pick", (x,))]
        elif step.name == "place":
            target = step.args[1]
            out += [Call("move_to_marker", (target,)), Call("place", (target,))]
        elif step.name == "opendrawer":
            h = step.args[0]
            out += [Call("move_to_marker", (h,)), Call("opendrawer", (h,))]
        elif step.name == "hand_over":
            out.append(Call("hand_over"))
    return out


def _solve(
    environment: Environment, atoms: list[pddl.Atom], order: pddl.Constraints | None = None
) -> list[Call] | None:
    if not atoms:
        return []
    ids = [m for atom in atoms for m in atom.args] + (order.ids() if order else [])
    hidden = order.hidden if order is not None else frozenset()
    steps = pddl.solve(environment, atoms, pddl.scope_for(environment, ids, hidden=hidden), order)
    return None if steps is None else _calls(steps)


def _picked(calls: Sequence[Call]) -> frozenset[str]:
    return frozenset(str(c.args[0]) for c in calls if c.name == "pick" and c.args)


def _solve_in_order(
    environment: Environment, literals: Sequence[GoalLiteral], order: pddl.Constraints | None = None
) -> list[Call] | None:
    """Reach the literals in the order the user gave them ("open the holders, then place ...").

    Each literal is planned from where the plan so far ends, keeping the earlier ones; when
    that runs into a dead end, the whole goal is planned at once instead. With an *order*
    (tall neighbours to move first) the whole goal is planned at once first: the planner
    is free to choose which object goes first.
    """
    if len(literals) < 2 or order:
        whole = _solve(environment, _atoms(literals), order)
        if whole is not None or len(literals) < 2:
            return whole
    calls: list[Call] = []
    state = environment
    for count in range(1, len(literals) + 1):
        wanted = _atoms(literals[:count])
        now = None if order is None else dataclasses.replace(order, moved=order.moved | _picked(calls))
        more = _solve(state, wanted, now)
        if more is None:
            return None if order else _solve(environment, _atoms(literals))
        if more:
            calls += more
            after = dry_run(calls, environment, REGISTRY).environment_after
            assert after is not None
            state = after
    return calls


def _why_not(literals: Sequence[GoalLiteral], environment: Environment) -> str:
    """Which literal cannot be reached on its own, in words."""
    for lit in literals:
        if isinstance(lit, OnTable):
            x = lit.object[0]
            if state_target(environment, x) is not None or environment.held() == environment.by_marker(x):
                return (
                    f"I cannot put {describe_id(x, environment)} back on the table: I can only put "
                    "objects into cases or onto other objects"
                )
        if isinstance(lit, PUSH_LITERALS):
            x = lit.object[0]
            if state_target(environment, x) is not None:
                return f"I can only push objects that stand on the table, and {describe_id(x, environment)} does not"
        if _solve(environment, _atoms([lit])) is None:
            return f"I cannot {wording.literal_in_words(lit, environment)}"
    names = ", ".join(wording.literal_in_words(lit, environment) for lit in literals)
    return f"I cannot do all of this together ({names}): there is not enough room or it is impossible"


# ---- pushes ---------------------------------------------------------------------------------
@dataclass
class _PushContext:
    initial: MarkerMap
    environment: Environment
    reason: str = ""
    notes: list[str] = field(default_factory=list)
    #: The push that found no way: (object, start (2,), goal (2,), world then).
    blocked: tuple[str, np.ndarray, np.ndarray, geometry.PredictedWorld] | None = None


def _pushes(
    literals: Sequence[PushLiteral], k: int, world: geometry.PredictedWorld, ctx: _PushContext, aside: bool = True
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
        if y not in ctx.initial:
            ctx.reason = f"I do not know where {describe_id(y, env)} is (its marker was not seen)"
            return None
        goal_xy = ctx.initial[y].position_m[:2]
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
    rest = _pushes(literals, k + 1, after, ctx)
    return None if rest is None else calls + rest


#: How many spots beside the target are searched for a push path.
BESIDE_SPOTS = 8


def _beside_path(
    space: geometry.PushSpace, world: geometry.PredictedWorld, x: str, y: str, side: str | None
) -> geometry.PushPath | None:
    """The fewest pushes that leave *x* next to *y* (on *side*, or any side): a lattice spot
    whose footprint clears *y*'s by the push margin, less than one push further away, and
    within half a push of *y*'s centre line on that side."""
    base = world.column_base(y)
    assert base is not None
    target = world.footprints().get(base) or geometry.Footprint.of(world.markers[y])
    spots: list[tuple[int, np.ndarray]] = []
    half = geometry.PUSH_STEP_M / 2
    for name in [side] if side else list(DIRECTION_VECTORS):
        d = DIRECTION_VECTORS[name]
        c, s = abs(math.cos(target.yaw_rad)), abs(math.sin(target.yaw_rad))
        reach = target.half_m[0] * (c * abs(d[0]) + s * abs(d[1])) + target.half_m[1] * (s * abs(d[0]) + c * abs(d[1]))
        near = reach + space.radius + 1e-6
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


def _occupants(world: geometry.PredictedWorld, mover: str, spot_xy: np.ndarray) -> list[str]:
    """Objects on the table whose footprint would touch *mover* standing at *spot_xy*."""
    radius = geometry.footprint_radius_m(world.markers[mover])
    out = []
    for key, info in world.markers.items():
        if key == mover or not world.on_table(key):
            continue
        if geometry.Footprint.of(info).distance_m(spot_xy) < radius:
            out.append(key)
    return out


def _make_way(
    literals: Sequence[PushLiteral],
    k: int,
    world: geometry.PredictedWorld,
    ctx: _PushContext,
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
    spot = ctx.initial[b].position_m[:2] if b in ctx.initial else world.markers[b].position_m[:2]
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
        rest = _pushes(literals, k, moved, ctx, aside=False)
        if rest is not None:
            ctx.notes.append(f"I first push {describe_id(b, env)} aside to make room")
            return calls + rest
    ctx.reason = f"I found no way to push {describe_id(b, env)} aside and back"
    return None


def _removals(literals: list[GoalLiteral]) -> list[tuple[str, str]]:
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


def _destinations(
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


# ---- planning a grounded goal -------------------------------------------------------------------
def _plan_once(
    literals: list[GoalLiteral], environment: Environment, markers: MarkerMap | None, order: pddl.Constraints
) -> PlanResult:
    """Calls reaching *literals* (one id per slot) keeping *order*; raises :class:`OfflinePlanError`."""
    terminal: list[GoalLiteral] = [lit for lit in literals if isinstance(lit, TERMINAL_LITERALS)]
    pushes: list[PushLiteral] = [lit for lit in literals if isinstance(lit, PUSH_LITERALS)]
    symbolic: list[GoalLiteral] = [lit for lit in literals if not isinstance(lit, TERMINAL_LITERALS + PUSH_LITERALS)]
    if len(terminal) > 1:
        names = " and ".join(describe_id(lit.slots()["object"][0], environment) for lit in terminal)
        raise OfflinePlanError(f"I can hold only one object at the end, not {names}")
    if not pushes:
        calls = _solve_in_order(environment, symbolic + terminal, order)
        if calls is None:
            raise OfflinePlanError(_why_not(symbolic + terminal, environment))
        return PlanResult(_finish(list(HEAD) + calls), literals)
    if markers is None:
        raise OfflinePlanError("to push I need the marker positions; run all_update() or give me a marker map")
    held = environment.held()
    removals = _removals(literals)
    for y, mover in removals:
        if y not in markers or mover not in markers:
            raise OfflinePlanError(f"I do not know where {describe_id(y, environment)} is (its marker was not seen)")
    involved = {m for lit in literals for ids in lit.slots().values() for m in ids}
    out_of_way = [y for y, _ in removals]
    reason = ""
    for _ in range(MAX_BLOCKERS + 1):
        options = [_destinations(y, literals, environment, markers) for y in out_of_way]
        if any(not choice for choice in options):
            y = out_of_way[[not c for c in options].index(True)]
            raise OfflinePlanError(
                f"{describe_id(y, environment)} must move out of the way first, but no case has room for it"
            )
        tried: list[_PushContext] = []
        for index, make_way in enumerate(itertools.product(*options)):
            if index >= MAX_MAKE_WAY:
                break
            extra = list(make_way)
            wanted: list[GoalLiteral] = [*symbolic, *extra, *pushes]
            stage1 = _solve_in_order(environment, wanted, order)
            if stage1 is None:
                reason = _why_not(wanted, environment)
                continue
            calls = list(HEAD) + stage1
            world = geometry.predict(calls, markers, held.marker_id if held is not None else None)
            ctx = _PushContext(markers, environment)
            push_calls = _pushes(pushes, 0, world, ctx)
            if push_calls is None:
                reason = ctx.reason
                tried.append(ctx)
                continue
            calls += push_calls
            notes = [_make_way_note(lit, environment) for lit in extra] + ctx.notes
            if terminal:
                middle = dry_run(calls, environment, REGISTRY).environment_after
                assert middle is not None
                later = dataclasses.replace(order, moved=order.moved | _picked(calls))
                stage3 = _solve(middle, _atoms([*terminal, *wanted]), later)
                if stage3 is None:
                    reason = _why_not(terminal, middle)
                    continue
                calls += stage3
            return PlanResult(_finish(calls), literals, notes, extra)
        # The first way of making room that was tried is the preferred one: free its push.
        more = next((b for c in tried if (b := _blockers(c, involved | set(out_of_way)))), [])
        if not more:
            break
        out_of_way += more
    raise OfflinePlanError(reason or "I found no way to make room for the pushes")


def plan_grounded(
    literals: list[GoalLiteral], environment: Environment, markers: MarkerMap | None, hints: PlanHints | None = None
) -> PlanResult:
    """Calls reaching *literals* (one id per slot); raises :class:`OfflinePlanError`.

    With a marker map, every pick and place is checked for room to lower the hand
    (:mod:`.hand`); where a tall neighbour stands in the way, the plan is made again with
    that neighbour moved first (when the goal moves it anyway), the object pushed clear
    of it, or the neighbour moved out of the way, in that order of preference.
    """
    repair = Repair(literals, environment, markers, hints or PlanHints())
    blocked: hand.Blocked | None = None
    for _ in range(MAX_REPAIRS + 2):
        try:
            result = _plan_once(literals, environment, markers, repair.order())
        except OfflinePlanError:
            if repair.relax():
                continue
            raise
        if markers is None:
            return result
        needed = [m for c in result.calls for m in c.args[:1] if isinstance(m, str) and m in repair.hidden]
        if needed:
            raise UnseenMarkerError(unseen_question(needed[0], environment))
        calls = repair.with_pushes(result.calls)
        blocked = hand.first_blocked(calls, markers, repair.held)
        if blocked is None:
            result.calls = calls
            result.notes = repair.notes + result.notes
            return result
        if not repair.fix(blocked, calls, result.make_way):
            break
    assert blocked is not None
    raise OfflinePlanError(repair.why(blocked))


def _blockers(ctx: _PushContext, keep: set[str]) -> list[str]:
    """Objects that, once out of the way, free the push that found no way: the nearest
    one that does it alone, else the nearest pair (empty when neither helps)."""
    if ctx.blocked is None:
        return []
    mover, start, goal_xy, world = ctx.blocked
    info = world.markers[mover]
    line = goal_xy - start

    def off_line(key: str) -> float:
        p = world.markers[key].position_m[:2] - start
        t = float(np.clip(np.dot(p, line) / max(float(np.dot(line, line)), 1e-9), 0.0, 1.0))
        return float(np.linalg.norm(p - t * line))

    candidates = sorted(
        (
            key
            for key, other in world.markers.items()
            if key not in keep and key != mover and world.on_table(key) and other.kind is not None
            and other.kind.graspable
        ),
        key=off_line,
    )
    tries = [[key] for key in candidates] + [list(pair) for pair in itertools.combinations(candidates[:3], 2)]
    for moved in tries:
        space = geometry.PushSpace(info, start, world.obstacles(exclude=[mover, *moved]))
        if space.search(goal_xy) is not None:
            return moved
    return []


def _make_way_note(lit: GoalLiteral, environment: Environment) -> str:
    slots = lit.slots()
    where = slots.get("container") or slots.get("support") or []
    word = "into" if isinstance(lit, Inside) else "onto"
    what = describe_id(slots["object"][0], environment)
    return f"{what} first goes {word} {describe_id(where[0], environment)} to make room"


def _finish(calls: list[Call]) -> list[Call]:
    if calls and calls[-1].name == "hand_over":
        return calls
    return [*calls, LOW]


def plan_calls(
    goal: Goal, environment: Environment, markers: MarkerMap | None = None, hints: PlanHints | None = None
) -> PlanResult:
    """The cheapest grounding of *goal* that can be planned; raises :class:`OfflinePlanError`.

    A plan whose steps the *hints* say the user turned down gives way to the next grounding
    that plans differently (when there is none, it is returned after all)."""
    problems = goal_problems(goal, environment)
    if problems:
        raise OfflinePlanError(problems[0])
    options = groundings(goal, environment, markers, hidden_ids(environment, markers))
    if not options:
        raise OfflinePlanError(
            "I cannot do all of this together: it puts an object in two places, stacks objects on each "
            "other in a circle, or needs more room than the cases have"
        )
    first_error: OfflinePlanError | None = None
    turned_down: PlanResult | None = None
    avoid = hints.avoid if hints is not None else frozenset()
    for literals in options[:MAX_GROUNDINGS]:
        try:
            result = plan_grounded(literals, environment, markers, hints)
        except OfflinePlanError as exc:
            first_error = first_error or exc
            continue
        if tuple(str(c) for c in result.calls) not in avoid:
            return result
        turned_down = turned_down or result
    if turned_down is not None:
        return turned_down
    assert first_error is not None
    raise first_error


# ---- TaskPlan -------------------------------------------------------------------------------------
def _object_names(calls: Sequence[Call], literals: Sequence[GoalLiteral], environment: Environment) -> list[str]:
    ids: dict[str, None] = {}
    for call in calls:
        if call.args and isinstance(call.args[0], str) and call.args[0].isdigit():
            ids[call.args[0]] = None
    for lit in literals:
        for slot in lit.slots().values():
            ids.update(dict.fromkeys(slot))
    out = []
    for marker_id in ids:
        entity = environment.by_marker(marker_id)
        if entity is not None:
            out.append(str(entity))
    return out


def task_plan(
    calls: Sequence[Call],
    environment: Environment,
    summary: str,
    question: str = "",
    literals: Sequence[GoalLiteral] = (),
) -> TaskPlan:
    """A TaskPlan for *calls*, checked by the registry's dry run (its end state is environment_after)."""
    sequence = [str(call) for call in calls]
    parsed = REGISTRY.parse_all(sequence)
    result = dry_run(parsed, environment, REGISTRY)
    if not result.ok:
        raise OfflinePlanError(f"the plan failed its own check: {result.issues[0]}")
    after = result.environment_after
    assert after is not None
    return TaskPlan(
        task_cohesion=TaskCohesion(
            task_sequence=sequence,
            step_instructions=wording.step_instructions(parsed, environment),
            object_name=_object_names(parsed, literals, environment),
        ),
        environment_before=environment,
        environment_after=after,
        instruction_summary=summary,
        question=question,
    )


def question_plan(environment: Environment, summary: str, question: str) -> TaskPlan:
    """A plan that does nothing and asks the user (empty task sequence)."""
    return task_plan([], environment, summary, question)


def _sentence(parts: Sequence[str]) -> str:
    """Parts as sentences: "A. B? C." (each starts with a capital and ends with a stop)."""
    pieces = [p.strip() for p in parts if p.strip()]
    return " ".join((p[0].upper() + p[1:]) if p[-1] in ".?!" else (p[0].upper() + p[1:] + ".") for p in pieces)


def plan_understanding(
    understanding: Understanding,
    environment: Environment,
    markers: MarkerMap | None = None,
    instruction: str = "",
    hints: PlanHints | None = None,
) -> TaskPlan:
    """The TaskPlan for a parsed instruction: a verified plan, or a question."""
    if understanding.questions:
        return question_plan(environment, instruction.strip(), _sentence(understanding.questions))
    goal = understanding.goal
    try:
        result = plan_calls(goal, environment, markers, hints)
    except UnseenMarkerError as exc:
        return question_plan(environment, instruction.strip() or goal.summary, _sentence([str(exc)]))
    except OfflinePlanError as exc:
        return question_plan(
            environment, instruction.strip() or goal.summary, _sentence([str(exc), *understanding.refusals])
            + " What should I do instead?"
        )
    summary = wording.summary(result.literals, environment)
    if goal.summary:
        summary = goal.summary
    summary = _sentence([summary, *understanding.notes, *result.notes])
    question = ""
    if understanding.refusals:
        question = _sentence(understanding.refusals) + " Is the rest of the plan what you want?"
    return task_plan(result.calls, environment, summary, question, result.literals + result.make_way)


def plan_from_goal(goal: Goal, environment: Environment, markers: MarkerMap | None = None) -> TaskPlan:
    """LLM+P: plan a goal an LLM filled in (see :func:`goal_json_schema`); a question when
    the goal names unknown objects or cannot be reached."""
    if goal.question.strip():
        return question_plan(environment, goal.summary, goal.question.strip())
    return plan_understanding(Understanding(goal=goal), environment, markers, goal.summary)


class SymbolicPlanner:
    """The offline planner, registered as ``symbolic``: no LLM, no network, no GPU.

    It remembers the goal of each plan it made (by the plan's content), so that
    :meth:`revise` can read the user's feedback as a change to that goal.
    """

    name = "symbolic"

    def __init__(self) -> None:
        self.memory = plan_feedback.GoalMemory()

    def plan(self, instruction: str, environment: Environment, markers: MarkerMap | None = None) -> TaskPlan:
        """A verified TaskPlan for *instruction*, or one whose ``question`` asks the user."""
        understanding = interpret(instruction, environment, markers)
        plan = plan_understanding(understanding, environment, markers, instruction)
        self.memory.remember(plan, plan_feedback.Remembered(understanding.goal, instruction))
        return plan

    def plan_goal(self, goal: Goal, environment: Environment, markers: MarkerMap | None = None) -> TaskPlan:
        plan = plan_from_goal(goal, environment, markers)
        self.memory.remember(plan, plan_feedback.Remembered(goal, goal.summary))
        return plan

    def revise(
        self, feedback: str, plan: TaskPlan | None, environment: Environment, markers: MarkerMap | None = None
    ) -> TaskPlan:
        """The plan changed by the user's *feedback* on *plan* (the previous one):
        corrections change its goal (:func:`leracs.planning.offline.feedback.revise_goal`),
        reported failures become hints, and the same steps are not proposed again when
        another way exists. Without a previous plan the feedback is a new instruction."""
        if plan is None:
            return self.plan(feedback, environment, markers)
        before = self.memory.recall(plan) or plan_feedback.goal_of(plan, environment, markers)
        revision = plan_feedback.revise_goal(
            feedback, before.goal, environment, markers, before.instruction, plan.question
        )
        steps = tuple(plan.task_cohesion.task_sequence)
        remembered = plan_feedback.Remembered(
            revision.goal,
            revision.instruction or before.instruction,
            _joined(before.pick_after, revision.pick_after),
            _joined(before.place_after, revision.place_after),
            before.avoid | ({steps} if steps and not revision.agreed else set()),
        )
        understanding = revision.understanding
        if not understanding.questions and revision.changes:
            understanding.notes = [*understanding.notes, "changed: " + "; ".join(revision.changes)]
        hints = PlanHints(remembered.pick_after, remembered.place_after, remembered.avoid)
        revised = plan_understanding(understanding, environment, markers, remembered.instruction, hints)
        self.memory.remember(revised, remembered)
        return revised

    def warm_up(self) -> None:
        """Load the planning engine now (about a second, once per process)."""
        pddl.warm_up()


def _joined(a: dict[str, frozenset[str]], b: dict[str, frozenset[str]]) -> dict[str, frozenset[str]]:
    out = dict(a)
    for key, value in b.items():
        out[key] = out.get(key, frozenset()) | value
    return out


def symbolic_planner(options: PlannerOptions | None = None) -> SymbolicPlanner:
    """The factory the planner registry names ``symbolic`` (it takes no options)."""
    return SymbolicPlanner()

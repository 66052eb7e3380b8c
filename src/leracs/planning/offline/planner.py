"""The ``symbolic`` planner: instruction -> goal -> PDDL plan + pushes -> verified TaskPlan.

1. :func:`~leracs.planning.offline.language.interpret` reads the instruction into a
   :class:`Goal` (or questions).
2. Choices ("one of the blocks") are grounded: every combination is scored by a cheap
   estimate (fewest moves, shortest carries, matching colours) and tried best first.
3. The symbolic part (into cases, onto objects, open drawers, hand over) is solved by
   pyperplan over the objects the goal involves (:mod:`pddl`); pushes are laid out on the
   5 cm lattice among the predicted footprints (:mod:`geometry`). To push X where Y stood,
   Y leaves first: into a case with room (or onto a free object), or, when Y is itself
   pushed later (a swap), pushed aside.
4. The calls follow the thesis's pattern (``all_update()``, ``init_constraints()``,
   ``move_to_marker``, ``grasp("open")``, ``pick``, ``move_to_marker``, ``place`` ...,
   ``move_camera_state_low()``; a hand-over ends with ``hand_over()``) and are checked
   with the primitive registry's :func:`~leracs.robot.dryrun.dry_run`, whose final state
   is the plan's ``environment_after``.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from leracs.errors import LeracsError
from leracs.planning.offline import geometry, pddl, wording
from leracs.planning.offline.goals import (
    PUSH_LITERALS,
    TERMINAL_LITERALS,
    AtPositionOf,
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
from leracs.planning.offline.references import describe_id
from leracs.planning.plan import TaskCohesion, TaskPlan
from leracs.robot.calls import Call
from leracs.robot.context import MotionConfig
from leracs.robot.dryrun import dry_run
from leracs.robot.markers import MarkerMap
from leracs.robot.primitives import REGISTRY
from leracs.robot.symbolic import capacity
from leracs.scene.entities import StateKind
from leracs.scene.environment import Environment

if TYPE_CHECKING:
    from leracs.planning.registry import PlannerOptions


class OfflinePlanError(LeracsError):
    """No plan reaches the goal; the message says why, in words for the user."""


HEAD = (Call("all_update"), Call("init_constraints"))
LOW = Call("move_camera_state_low")
#: Where the hand-over pose is on the table plane (m), for choosing the nearest object.
HAND_OVER_XY_M = np.array(MotionConfig().hand_over[:2])
#: At most this many groundings of a goal's choices are planned before giving up.
MAX_GROUNDINGS = 12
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
def _state_target(environment: Environment, marker_id: str) -> str | None:
    entity = environment.by_marker(marker_id)
    state = environment.object_states.get(str(entity)) if entity is not None else None
    if state is None or state.target is None:
        return None
    return state.target.marker_id


def _distance(markers: MarkerMap | None, a: str, b: str) -> float:
    if markers is None or a not in markers or b not in markers:
        return 0.0
    return geometry.distance_m(markers[a], markers[b])


def _literal_cost(literal: GoalLiteral, environment: Environment, markers: MarkerMap | None) -> float:
    """A cheap estimate of the work a grounded literal takes (moves + metres)."""
    if isinstance(literal, Inside | OnTop):
        x = literal.object[0]
        y = literal.container[0] if isinstance(literal, Inside) else literal.support[0]
        if _state_target(environment, x) == y:
            return 0.0
        a, b = environment.by_marker(x), environment.by_marker(y)
        colour = 0.3 if a is not None and b is not None and a.colour != b.colour else 0.0
        blocked = 0.5 * sum(
            1
            for o in environment.objects
            if o.marker_id not in (x, y) and _state_target(environment, o.marker_id or "") in (x, y)
        )
        return 1.0 + _distance(markers, x, y) + colour + blocked
    if isinstance(literal, HandOver | Hold):
        x = literal.object[0]
        if markers is not None and x in markers:
            return 1.0 + float(np.linalg.norm(markers[x].position_m[:2] - HAND_OVER_XY_M))
        return 1.0
    if isinstance(literal, AtPositionOf | PushToward):
        return 2.0 + _distance(markers, literal.object[0], literal.target[0])
    if isinstance(literal, DrawerOpen):
        holder = environment.by_marker(literal.holder[0])
        state = environment.state_of(holder) if holder is not None else None
        return 0.0 if state is not None and state.kind is StateKind.OPEN else 1.0
    return 1.0


def _single(literal: GoalLiteral, choice: dict[str, str]) -> GoalLiteral:
    return literal.model_copy(update={name: [choice[name]] for name in choice})


def groundings(goal: Goal, environment: Environment, markers: MarkerMap | None) -> list[list[GoalLiteral]]:
    """Every way to fix the goal's choices, cheapest first (at most a few hundred tried)."""
    per_literal: list[list[GoalLiteral]] = []
    for literal in goal.literals:
        slots = literal.slots()
        names = list(slots)
        options: list[tuple[float, GoalLiteral]] = []
        for values in itertools.product(*(slots[n] for n in names)):
            if len(set(values)) < len(values):
                continue  # "one of the blocks on the other block": not the same one
            single = _single(literal, dict(zip(names, values, strict=True)))
            options.append((_literal_cost(single, environment, markers), single))
        options.sort(key=lambda item: item[0])
        if not options:
            return []
        per_literal.append([lit for _, lit in options[:6]])
    scored: list[tuple[float, int, list[GoalLiteral]]] = []
    for index, combo in enumerate(itertools.product(*per_literal)):
        chosen = list(combo)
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
            where[x] = y
    for container, count in load.items():
        entity = environment.by_marker(container)
        if entity is None or count > (capacity(entity) or 0):
            return False
    for group in goal.separate:
        boxes = [where[m] for m in group if m in where]
        if len(set(boxes)) < len(boxes):
            return False
    movers = [lit.object[0] for lit in literals if isinstance(lit, AtPositionOf)]
    targets = [lit.target[0] for lit in literals if isinstance(lit, AtPositionOf)]
    return len(set(movers)) == len(movers) and len(set(targets)) == len(targets)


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


def _solve(environment: Environment, atoms: list[pddl.Atom]) -> list[Call] | None:
    if not atoms:
        return []
    ids = [m for atom in atoms for m in atom.args]
    steps = pddl.solve(environment, atoms, pddl.scope_for(environment, ids))
    return None if steps is None else _calls(steps)


def _solve_in_order(environment: Environment, literals: Sequence[GoalLiteral]) -> list[Call] | None:
    """Reach the literals in the order the user gave them ("open the holders, then place ...").

    Each literal is planned from where the plan so far ends, keeping the earlier ones; when
    that runs into a dead end, the whole goal is planned at once instead.
    """
    if len(literals) < 2:
        return _solve(environment, _atoms(literals))
    calls: list[Call] = []
    state = environment
    for count in range(1, len(literals) + 1):
        wanted = _atoms(literals[:count])
        more = _solve(state, wanted)
        if more is None:
            return _solve(environment, _atoms(literals))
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
            if _state_target(environment, x) is not None or environment.held() == environment.by_marker(x):
                return (
                    f"I cannot put {describe_id(x, environment)} back on the table: I can only put "
                    "objects into cases or onto other objects"
                )
        if isinstance(lit, PUSH_LITERALS):
            x = lit.object[0]
            if _state_target(environment, x) is not None:
                return f"I can only push objects that stand on the table, and {describe_id(x, environment)} does not"
        if _solve(environment, _atoms([lit])) is None:
            return f"I cannot {wording.literal_in_words(lit, environment)}"
    names = ", ".join(wording.literal_in_words(lit, environment) for lit in literals)
    return f"I cannot do all of this together ({names}): there is not enough room or it is impossible"


# ---- pushes ---------------------------------------------------------------------------------
def _push_call(x: str, directions: Sequence[str]) -> list[Call]:
    return [Call("move_to_marker", (x,)), Call("grasp", ("open",)), Call("push", (x, tuple(directions)))]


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
    if isinstance(lit, Push):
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
    calls = _push_call(x, directions) if directions else []
    for call in calls:
        after.apply(call)
    rest = _pushes(literals, k + 1, after, ctx)
    return None if rest is None else calls + rest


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
        calls = _push_call(b, option.directions)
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
        if m is None or m == y:
            continue
        room = capacity(entity)
        taken = sum(1 for o in environment.objects if _state_target(environment, o.marker_id or "") == m)
        if room is not None and entity.kind == "case":
            if taken + load.get(m, 0) < room:
                boxes.append((_distance(markers, y, m), Inside(object=[y], container=[m])))
        elif room is None and m not in involved and taken == 0 and _state_target(environment, m) is None:
            state = environment.state_of(entity)
            if state is not None and state.kind is StateKind.ON_SOMETHING and entity.kind in ("cube", "block"):
                tops.append((_distance(markers, y, m), OnTop(object=[y], support=[m])))
    boxes.sort(key=lambda item: item[0])
    tops.sort(key=lambda item: item[0])
    return [lit for _, lit in boxes] + [lit for _, lit in tops]


# ---- planning a grounded goal -------------------------------------------------------------------
def plan_grounded(
    literals: list[GoalLiteral], environment: Environment, markers: MarkerMap | None
) -> PlanResult:
    """Calls reaching *literals* (one id per slot); raises :class:`OfflinePlanError`."""
    terminal: list[GoalLiteral] = [lit for lit in literals if isinstance(lit, TERMINAL_LITERALS)]
    pushes: list[PushLiteral] = [lit for lit in literals if isinstance(lit, PUSH_LITERALS)]
    symbolic: list[GoalLiteral] = [lit for lit in literals if not isinstance(lit, TERMINAL_LITERALS + PUSH_LITERALS)]
    if len(terminal) > 1:
        names = " and ".join(describe_id(lit.slots()["object"][0], environment) for lit in terminal)
        raise OfflinePlanError(f"I can hold only one object at the end, not {names}")
    if not pushes:
        calls = _solve_in_order(environment, symbolic + terminal)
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
        ctx = _PushContext(markers, environment)
        for index, make_way in enumerate(itertools.product(*options)):
            if index >= MAX_MAKE_WAY:
                break
            extra = list(make_way)
            wanted: list[GoalLiteral] = [*symbolic, *extra, *pushes]
            stage1 = _solve_in_order(environment, wanted)
            if stage1 is None:
                reason = _why_not(wanted, environment)
                continue
            calls = list(HEAD) + stage1
            world = geometry.predict(calls, markers, held.marker_id if held is not None else None)
            ctx = _PushContext(markers, environment)
            push_calls = _pushes(pushes, 0, world, ctx)
            if push_calls is None:
                reason = ctx.reason
                continue
            calls += push_calls
            notes = [_make_way_note(lit, environment) for lit in extra] + ctx.notes
            if terminal:
                middle = dry_run(calls, environment, REGISTRY).environment_after
                assert middle is not None
                stage3 = _solve(middle, _atoms([*terminal, *wanted]))
                if stage3 is None:
                    reason = _why_not(terminal, middle)
                    continue
                calls += stage3
            return PlanResult(_finish(calls), literals, notes, extra)
        blocker = _blocker(ctx, involved | set(out_of_way))
        if blocker is None:
            break
        out_of_way.append(blocker)
    raise OfflinePlanError(reason or "I found no way to make room for the pushes")


def _blocker(ctx: _PushContext, keep: set[str]) -> str | None:
    """An object that, once out of the way, frees the push that found no way (nearest first)."""
    if ctx.blocked is None:
        return None
    mover, start, goal_xy, world = ctx.blocked
    info = world.markers[mover]
    line = goal_xy - start

    def off_line(key: str) -> float:
        p = world.markers[key].position_m[:2] - start
        t = float(np.clip(np.dot(p, line) / max(float(np.dot(line, line)), 1e-9), 0.0, 1.0))
        return float(np.linalg.norm(p - t * line))

    candidates = [
        key
        for key, other in world.markers.items()
        if key not in keep and key != mover and world.on_table(key) and other.kind is not None and other.kind.graspable
    ]
    for key in sorted(candidates, key=off_line):
        space = geometry.PushSpace(info, start, world.obstacles(exclude=[mover, key]))
        if space.search(goal_xy) is not None:
            return key
    return None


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


def plan_calls(goal: Goal, environment: Environment, markers: MarkerMap | None = None) -> PlanResult:
    """The cheapest grounding of *goal* that can be planned; raises :class:`OfflinePlanError`."""
    problems = goal_problems(goal, environment)
    if problems:
        raise OfflinePlanError(problems[0])
    options = groundings(goal, environment, markers)
    if not options:
        raise OfflinePlanError("the goal's choices contradict each other (same object twice, or no room)")
    first_error: OfflinePlanError | None = None
    for literals in options[:MAX_GROUNDINGS]:
        try:
            return plan_grounded(literals, environment, markers)
        except OfflinePlanError as exc:
            first_error = first_error or exc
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
    """Parts joined into one sentence: "A; b; c." (a question keeps its question mark)."""
    pieces = [p.strip() for p in parts if p.strip()]
    if not pieces:
        return ""
    text = " ".join(p if p[-1] in ".?!" else p + "." for p in pieces)
    return text[0].upper() + text[1:]


def plan_understanding(
    understanding: Understanding,
    environment: Environment,
    markers: MarkerMap | None = None,
    instruction: str = "",
) -> TaskPlan:
    """The TaskPlan for a parsed instruction: a verified plan, or a question."""
    if understanding.questions:
        return question_plan(environment, instruction.strip(), _sentence(understanding.questions))
    goal = understanding.goal
    try:
        result = plan_calls(goal, environment, markers)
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
    """The offline planner, registered as ``symbolic``: no LLM, no network, no GPU."""

    name = "symbolic"

    def plan(self, instruction: str, environment: Environment, markers: MarkerMap | None = None) -> TaskPlan:
        """A verified TaskPlan for *instruction*, or one whose ``question`` asks the user."""
        understanding = interpret(instruction, environment, markers)
        return plan_understanding(understanding, environment, markers, instruction)

    def plan_goal(self, goal: Goal, environment: Environment, markers: MarkerMap | None = None) -> TaskPlan:
        return plan_from_goal(goal, environment, markers)

    def warm_up(self) -> None:
        """Load the planning engine now (about a second, once per process)."""
        pddl.warm_up()


def symbolic_planner(options: PlannerOptions | None = None) -> SymbolicPlanner:
    """The factory the planner registry names ``symbolic`` (it takes no options)."""
    return SymbolicPlanner()

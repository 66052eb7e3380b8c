"""Planning a grounded goal: the symbolic part by pyperplan (:mod:`pddl`), then the pushes
(:mod:`pushing`), then what ends in the hand and what the user wants done with an object
after pushing it ("push the fuse forward once, then hand it to me"), then room for the hand
(:mod:`hand`, :mod:`repair`); :func:`plan_calls` tries the groundings of a goal best first.
"""

from __future__ import annotations

import dataclasses
import itertools
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from leracs.planning import forward
from leracs.planning import goal as goals
from leracs.planning.symbolic import geometry, hand, pddl, wording
from leracs.planning.symbolic.facts import hidden_ids, state_target
from leracs.planning.symbolic.grounding import (
    HEAD,
    LOW,
    MAX_BLOCKERS,
    MAX_GROUNDINGS,
    MAX_MAKE_WAY,
    OfflinePlanError,
    PlanResult,
    UnseenMarkerError,
    groundings,
    unseen_question,
)
from leracs.planning.symbolic.pushing import PushContext, destinations, plan_pushes
from leracs.planning.symbolic.pushing import removals as push_removals
from leracs.planning.symbolic.references import describe_id
from leracs.planning.symbolic.repair import MAX_REPAIRS, PlanHints, Repair
from leracs.robot.calls import Call
from leracs.robot.dryrun import dry_run
from leracs.robot.markers import MarkerMap
from leracs.robot.primitives import REGISTRY
from leracs.scene.environment import Environment

if TYPE_CHECKING:
    pass


# ---- the symbolic part ---------------------------------------------------------------------
def _atoms(literals: Sequence[goals.GoalLiteral]) -> list[pddl.Atom]:
    out: list[pddl.Atom] = []
    for lit in literals:
        if isinstance(lit, goals.Inside):
            out.append(pddl.Atom("inside", (lit.object[0], lit.container[0])))
        elif isinstance(lit, goals.OnTop):
            out.append(pddl.Atom("on", (lit.object[0], lit.support[0])))
        elif isinstance(lit, goals.OnTable):
            out.append(pddl.Atom("on_table", (lit.object[0],)))
        elif isinstance(lit, goals.DrawerOpen):
            out.append(pddl.Atom("open", (lit.holder[0],)))
        elif isinstance(lit, goals.HandOver):
            out.append(pddl.Atom("handed", (lit.object[0],)))
        elif isinstance(lit, goals.Hold):
            out.append(pddl.Atom("holding", (lit.object[0],)))
        elif isinstance(lit, goals.PUSH_LITERALS):
            # A push needs the object on the table with nothing on it, and an empty hand:
            # what is lifted off it is put somewhere, not held through the push.
            x = lit.object[0]
            out += [pddl.Atom("on_table", (x,)), pddl.Atom("clear", (x,)), pddl.Atom("hand_free", ())]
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
    environment: Environment, literals: Sequence[goals.GoalLiteral], order: pddl.Constraints | None = None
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


def _after_pushes(literals: Sequence[goals.GoalLiteral]) -> list[goals.GoalLiteral]:
    """Placements of an object the user wants pushed first ("push the blue cube left, then
    put it in the red case"): they are planned after the pushes, not before."""
    pushed: set[str] = set()
    out: list[goals.GoalLiteral] = []
    for lit in literals:
        if isinstance(lit, goals.PUSH_LITERALS):
            pushed.add(lit.object[0])
        elif not isinstance(lit, goals.TERMINAL_LITERALS) and lit.subject()[0] in pushed:
            out.append(lit)
    return out


def _pushed_stay(pushes: Sequence[goals.PushLiteral], last: Sequence[goals.GoalLiteral]) -> list[pddl.Atom]:
    """What keeps the pushed objects where the pushes left them while the last steps run:
    on the table and clear, unless a last step moves the object itself."""
    moved = {lit.subject()[0] for lit in last}
    out: list[pddl.Atom] = []
    for lit in pushes:
        if lit.object[0] not in moved:
            out += [pddl.Atom("on_table", (lit.object[0],)), pddl.Atom("clear", (lit.object[0],))]
    return out


def _why_not(literals: Sequence[goals.GoalLiteral], environment: Environment) -> str:
    """Which literal cannot be reached on its own, in words."""
    for lit in literals:
        if isinstance(lit, goals.OnTable):
            x = lit.object[0]
            if state_target(environment, x) is not None or environment.held() == environment.by_marker(x):
                return (
                    f"I cannot put {describe_id(x, environment)} back on the table: I can only put "
                    "objects into cases or onto other objects"
                )
        if isinstance(lit, goals.PUSH_LITERALS):
            x = lit.object[0]
            if state_target(environment, x) is not None:
                return f"I can only push objects that stand on the table, and {describe_id(x, environment)} does not"
        if _solve(environment, _atoms([lit])) is None:
            return f"I cannot {wording.literal_in_words(lit, environment)}"
    names = ", ".join(wording.literal_in_words(lit, environment) for lit in literals)
    return f"I cannot do all of this together ({names}): there is not enough room or it is impossible"



# ---- planning a grounded goal -------------------------------------------------------------------
def _plan_once(
    literals: list[goals.GoalLiteral],
    environment: Environment,
    markers: MarkerMap | None,
    order: pddl.Constraints,
    spots: dict[str, tuple[float, float]] | None = None,
) -> PlanResult:
    """Calls reaching *literals* (one id per slot) keeping *order*; raises :class:`OfflinePlanError`."""
    terminal: list[goals.GoalLiteral] = [lit for lit in literals if isinstance(lit, goals.TERMINAL_LITERALS)]
    pushes: list[goals.PushLiteral] = [lit for lit in literals if isinstance(lit, goals.PUSH_LITERALS)]
    symbolic: list[goals.GoalLiteral] = [
        lit for lit in literals if not isinstance(lit, goals.TERMINAL_LITERALS + goals.PUSH_LITERALS)
    ]
    after_push = _after_pushes(literals)
    symbolic = [lit for lit in symbolic if lit not in after_push]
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
    removals = push_removals(literals)
    for y, mover in removals:
        if y not in markers or mover not in markers:
            raise OfflinePlanError(f"I do not know where {describe_id(y, environment)} is (its marker was not seen)")
    involved = {m for lit in literals for ids in lit.slots().values() for m in ids}
    out_of_way = [y for y, _ in removals]
    reason = ""
    for _ in range(MAX_BLOCKERS + 1):
        options = [destinations(y, literals, environment, markers) for y in out_of_way]
        if any(not choice for choice in options):
            y = out_of_way[[not c for c in options].index(True)]
            raise OfflinePlanError(
                f"{describe_id(y, environment)} must move out of the way first, but no case has room for it"
            )
        tried: list[PushContext] = []
        for index, make_way in enumerate(itertools.product(*options)):
            if index >= MAX_MAKE_WAY:
                break
            extra = list(make_way)
            wanted: list[goals.GoalLiteral] = [*symbolic, *extra, *pushes]
            stage1 = _solve_in_order(environment, wanted, order)
            if stage1 is None:
                reason = _why_not(wanted, environment)
                continue
            calls = list(HEAD) + stage1
            world = forward.predict(calls, markers, held.marker_id if held is not None else None)
            ctx = PushContext(markers, environment, dict(spots or {}))
            push_calls = plan_pushes(pushes, 0, world, ctx)
            if push_calls is None:
                reason = ctx.reason
                tried.append(ctx)
                continue
            calls += push_calls
            notes = [_make_way_note(lit, environment) for lit in extra] + ctx.notes
            if terminal or after_push:
                middle = dry_run(calls, environment, REGISTRY).environment_after
                assert middle is not None
                later = dataclasses.replace(order, moved=order.moved | _picked(calls))
                last = [*after_push, *terminal]
                kept = _atoms([*symbolic, *extra]) + _pushed_stay(pushes, last)
                stage3 = _solve(middle, list(dict.fromkeys(_atoms(last) + kept)), later)
                if stage3 is None:
                    reason = _why_not(last, middle)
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
    literals: list[goals.GoalLiteral],
    environment: Environment,
    markers: MarkerMap | None,
    hints: PlanHints | None = None,
) -> PlanResult:
    """Calls reaching *literals* (one id per slot); raises :class:`OfflinePlanError`.

    With a marker map, every pick and place is checked for room to lower the hand
    (:mod:`.hand`); where a tall neighbour stands in the way, the plan is made again with
    that neighbour moved first (when the goal moves it anyway), the object pushed clear
    of it, or the neighbour moved out of the way, in that order of preference.
    """
    hints = hints or PlanHints()
    repair = Repair(literals, environment, markers, hints)
    blocked: hand.Blocked | None = None
    for _ in range(MAX_REPAIRS + 2):
        try:
            result = _plan_once(literals, environment, markers, repair.order(), hints.spots)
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


def _blockers(ctx: PushContext, keep: set[str]) -> list[str]:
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


def _make_way_note(lit: goals.GoalLiteral, environment: Environment) -> str:
    slots = lit.slots()
    where = slots.get("container") or slots.get("support") or []
    word = "into" if isinstance(lit, goals.Inside) else "onto"
    what = describe_id(slots["object"][0], environment)
    return f"{what} first goes {word} {describe_id(where[0], environment)} to make room"


def _finish(calls: list[Call]) -> list[Call]:
    if calls and calls[-1].name == "hand_over":
        return calls
    return [*calls, LOW]


def plan_calls(
    goal: goals.Goal, environment: Environment, markers: MarkerMap | None = None, hints: PlanHints | None = None
) -> PlanResult:
    """The cheapest grounding of *goal* that can be planned; raises :class:`OfflinePlanError`.

    A plan whose steps the *hints* say the user turned down gives way to the next grounding
    that plans differently (when there is none, it is returned after all)."""
    problems = goals.goal_problems(goal, environment)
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



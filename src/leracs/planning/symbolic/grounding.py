"""Grounding a goal's choices and the errors of the offline planner.

"One of the blocks", "two towers": every combination of a goal's choices is scored by a
cheap estimate (fewest moves, shortest carries, matching colours, a cube on a rectangle)
and tried best first (:func:`groundings`); objects whose marker the robot does not see are
left out, and a literal that needs one raises :class:`UnseenMarkerError`.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field

import numpy as np

from leracs.errors import LeracsError
from leracs.planning import goal as goals
from leracs.planning.symbolic.facts import distance_between, state_target
from leracs.planning.symbolic.references import describe
from leracs.robot.calls import Call
from leracs.robot.context import MotionConfig
from leracs.robot.markers import MarkerMap
from leracs.robot.symbolic import capacity
from leracs.scene.entities import StateKind
from leracs.scene.environment import Environment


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
    literals: list[goals.GoalLiteral]
    notes: list[str] = field(default_factory=list)
    make_way: list[goals.GoalLiteral] = field(default_factory=list)



# ---- grounding -----------------------------------------------------------------------------
def _height(marker_id: str, environment: Environment, markers: MarkerMap | None) -> float:
    """How tall the object is (m): from the marker map, else by kind (for tower choices)."""
    if markers is not None and marker_id in markers:
        return markers[marker_id].height_m
    entity = environment.by_marker(marker_id)
    return 0.09 if entity is not None and entity.kind == "rectangle" else 0.045


def _top_heavy(literal: goals.GoalLiteral, environment: Environment, markers: MarkerMap | None) -> float:
    """A small cost for stacking onto a shorter object (0.25) or one as tall (0.1): towers
    are built as the thesis's, a cube on a rectangle."""
    if not isinstance(literal, goals.OnTop):
        return 0.0
    top, base = _height(literal.object[0], environment, markers), _height(literal.support[0], environment, markers)
    if top > base + 1e-6:
        return 0.25
    return 0.1 if abs(top - base) <= 1e-6 else 0.0


def _literal_cost(literal: goals.GoalLiteral, environment: Environment, markers: MarkerMap | None) -> float:
    """A cheap estimate of the work a grounded literal takes (moves + metres)."""
    if isinstance(literal, goals.Inside | goals.OnTop):
        x = literal.object[0]
        y = literal.container[0] if isinstance(literal, goals.Inside) else literal.support[0]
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
    if isinstance(literal, goals.Beside):
        return 2.0 + distance_between(markers, literal.object[0], literal.target[0])
    if isinstance(literal, goals.HandOver | goals.Hold):
        x = literal.object[0]
        if markers is not None and x in markers:
            return 1.0 + float(np.linalg.norm(markers[x].position_m[:2] - HAND_OVER_XY_M))
        return 1.0
    if isinstance(literal, goals.AtPositionOf | goals.PushToward):
        return 2.0 + distance_between(markers, literal.object[0], literal.target[0])
    if isinstance(literal, goals.DrawerOpen):
        holder = environment.by_marker(literal.holder[0])
        state = environment.state_of(holder) if holder is not None else None
        return 0.0 if state is not None and state.kind is StateKind.OPEN else 1.0
    return 1.0


def _single(literal: goals.GoalLiteral, choice: dict[str, str]) -> goals.GoalLiteral:
    return literal.model_copy(update={name: [choice[name]] for name in choice})


def groundings(
    goal: goals.Goal, environment: Environment, markers: MarkerMap | None, hidden: frozenset[str] = frozenset()
) -> list[list[goals.GoalLiteral]]:
    """Every way to fix the goal's choices, cheapest first (at most a few hundred tried);
    objects in *hidden* (no marker seen) are left out, and a literal that needs one raises
    :class:`UnseenMarkerError`."""
    per_literal: list[list[goals.GoalLiteral]] = []
    for literal in goal.literals:
        slots = literal.slots()
        names = list(slots)
        options: list[tuple[float, goals.GoalLiteral]] = []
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
    scored: list[tuple[float, int, list[goals.GoalLiteral]]] = []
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


def _consistent(literals: list[goals.GoalLiteral], goal: goals.Goal, environment: Environment) -> bool:
    where: dict[str, str] = {}
    load: dict[str, int] = {}
    carried: set[str] = set()
    for lit in literals:
        if isinstance(lit, goals.Inside):
            x, c = lit.object[0], lit.container[0]
            if where.get(x, c) != c:
                return False
            where[x] = c
            load[c] = load.get(c, 0) + 1
        if isinstance(lit, goals.OnTop):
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
    movers = [lit.object[0] for lit in literals if isinstance(lit, goals.AtPositionOf)]
    targets = [lit.target[0] for lit in literals if isinstance(lit, goals.AtPositionOf)]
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



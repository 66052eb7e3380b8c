"""The tabletop domain in PDDL (through unified-planning), solved with pyperplan.

Plain STRIPS, as pyperplan needs: typed objects ``item`` (what the gripper moves) and
``container`` (cases, fuse holders). A container's free room is one of three levels,
``room_two``, ``room_one``, ``full`` (a case holds two objects, a fuse holder one, so an
empty holder starts at ``room_one``); counting levels instead of naming slots keeps the
search free of symmetric states. The actions mirror the primitive registry's
preconditions and effects (:mod:`leracs.robot.primitives`): picking needs a free hand and
nothing on top; placing needs a held object and a clear support or room in a container
that accepts it (a fuse holder only once opened); ``hand_over`` ends the plan. A problem may
add :class:`Constraints` (what must move before an object is picked or something is put
somewhere, which objects stay out of containers). Each action becomes the
thesis's primitive pattern (``move_to_marker``, ``grasp("open")``, ``pick`` ...) in
:mod:`leracs.planning.symbolic.planner`.

unified-planning costs about a second to import, so it is imported on first use and the
engine is created once per process (its credits banner is switched off).
"""

from __future__ import annotations

import threading
from dataclasses import dataclass, field
from typing import Any

from leracs.errors import LeracsError
from leracs.robot.symbolic import capacity, is_graspable
from leracs.scene.entities import Entity, StateKind
from leracs.scene.environment import Environment


class SymbolicPlanningError(LeracsError):
    """The planning engine failed or is not installed."""


@dataclass(frozen=True)
class Atom:
    """A goal condition over marker ids, e.g. ``Atom("inside", ("3", "2"))``.

    Names: ``inside(item, container)``, ``on(item, item)``, ``on_table(item)``,
    ``clear(item)``, ``holding(item)``, ``handed(item)``, ``open(container)``, ``hand_free()``.
    """

    name: str
    args: tuple[str, ...]


@dataclass(frozen=True)
class Step:
    """One action of the symbolic plan, over marker ids."""

    name: str  # pick | place | opendrawer | hand_over
    args: tuple[str, ...]


ATOM_NAMES = ("inside", "on", "on_table", "clear", "holding", "handed", "open", "hand_free")


@dataclass(frozen=True)
class Constraints:
    """What must have moved before the hand can go somewhere, by marker id: ``pick[x]``
    lists what must be picked up before *x* is picked, ``place[t]`` what must be picked up
    before anything is put onto or into *t* (tall neighbours in the hand's way).
    ``moved`` lists what was picked earlier in the plan (those conditions hold already);
    ``stack_only`` items may go onto other items but into no container, ``extra`` names
    objects to add to the problem (somewhere to put them), and ``hidden`` objects (the
    robot does not see their markers) are never used as somewhere to put things."""

    pick: dict[str, frozenset[str]] = field(default_factory=dict)
    place: dict[str, frozenset[str]] = field(default_factory=dict)
    moved: frozenset[str] = frozenset()
    stack_only: frozenset[str] = frozenset()
    extra: frozenset[str] = frozenset()
    hidden: frozenset[str] = frozenset()

    def ids(self) -> list[str]:
        """Every marker id the order names (all must be in the problem)."""
        out: dict[str, None] = dict.fromkeys(sorted(self.stack_only | self.extra))
        for table in (self.pick, self.place):
            for key, blockers in table.items():
                out[key] = None
                out.update(dict.fromkeys(sorted(blockers)))
        return list(out)

    def __bool__(self) -> bool:
        return bool(self.pick or self.place or self.stack_only)


@dataclass
class Scope:
    """The marker ids a problem plans over: items and containers."""

    items: list[str] = field(default_factory=list)
    containers: list[str] = field(default_factory=list)


def scope_for(
    environment: Environment, goal_ids: list[str], spare_containers: bool = True, hidden: frozenset[str] = frozenset()
) -> Scope:
    """Cut the problem to the goal's objects and what blocks them.

    Items: the goal's items, whatever stands on them or in the goal's containers
    (recursively), and the held object. Containers: the goal's, those holding a scoped
    item, and (with *spare_containers*) every other container with room, as somewhere to
    put what is in the way.
    """
    by_id = {o.marker_id: o for o in environment.objects if o.marker_id is not None}
    support = _supports(environment, by_id)
    items: dict[str, None] = {}
    containers: dict[str, None] = {}
    for marker_id in goal_ids:
        entity = by_id.get(marker_id)
        if entity is None:
            continue
        if capacity(entity) is not None:
            containers[marker_id] = None
        elif is_graspable(entity):
            items[marker_id] = None
    held = environment.held()
    if held is not None and held.marker_id is not None:
        items[held.marker_id] = None
    changed = True
    while changed:
        changed = False
        for marker_id, under in support.items():
            if under is None:
                continue
            # whatever stands on or in a scoped object may be in the way
            if (under in items or under in containers) and marker_id not in items:
                items[marker_id] = None
                changed = True
            # a scoped item inside a container: that container is part of the problem
            if marker_id in items and under not in items and under not in containers:
                if capacity(by_id[under]) is not None:
                    containers[under] = None
                    changed = True
                elif is_graspable(by_id[under]):
                    items[under] = None
                    changed = True
    if spare_containers and items:
        for marker_id, entity in by_id.items():
            room = capacity(entity)
            if room is None or marker_id in containers or marker_id in hidden:
                continue
            if sum(1 for under in support.values() if under == marker_id) < room:
                containers[marker_id] = None
    return Scope(list(items), list(containers))


def _supports(environment: Environment, by_id: dict[str, Entity]) -> dict[str, str | None]:
    """What each object stands on or in (a marker id), None for the table or the hand."""
    out: dict[str, str | None] = {}
    for marker_id, entity in by_id.items():
        state = environment.object_states.get(str(entity))
        target = state.target if state is not None else None
        if (
            state is not None
            and state.kind in (StateKind.ON_SOMETHING, StateKind.INSIDE_SOMETHING)
            and target is not None
            and target.marker_id is not None
            and target.marker_id in by_id
        ):
            out[marker_id] = target.marker_id
        else:
            out[marker_id] = None
    return out


class _Domain:
    """The unified-planning types, fluents, actions and engine, built once."""

    _lock = threading.Lock()
    _instance: _Domain | None = None

    def __init__(self) -> None:
        try:
            import unified_planning.shortcuts as ups
            from unified_planning.engines import PlanGenerationResultStatus
        except ImportError as exc:  # pragma: no cover - a broken installation
            raise SymbolicPlanningError(
                f"the offline planner needs unified-planning and up-pyperplan: {exc}"
            ) from None
        ups.get_environment().credits_stream = None
        self.ups = ups
        self.solved = {
            PlanGenerationResultStatus.SOLVED_SATISFICING,
            PlanGenerationResultStatus.SOLVED_OPTIMALLY,
        }
        item, box = ups.UserType("item"), ups.UserType("container")
        self.types = {"item": item, "container": box}
        b = ups.BoolType()
        f = {
            "on_table": ups.Fluent("on_table", b, x=item),
            "on": ups.Fluent("on", b, x=item, y=item),
            "inside": ups.Fluent("inside", b, x=item, c=box),
            "room_two": ups.Fluent("room_two", b, c=box),
            "room_one": ups.Fluent("room_one", b, c=box),
            "full": ups.Fluent("full", b, c=box),
            "clear": ups.Fluent("clear", b, x=item),
            "down": ups.Fluent("down", b, x=item),
            "holding": ups.Fluent("holding", b, x=item),
            "hand_free": ups.Fluent("hand_free", b),
            "accepts": ups.Fluent("accepts", b, c=box),
            "drawer": ups.Fluent("drawer", b, c=box),
            "open": ups.Fluent("open", b, c=box),
            "handed": ups.Fluent("handed", b, x=item),
            "active": ups.Fluent("active", b),
            # ordering: an item may be picked (free), a container or support placed into
            # or onto (reach_in, reach_on), once what blocks the hand there has moved
            "moved": ups.Fluent("moved", b, x=item),
            "free": ups.Fluent("free", b, x=item),
            "reach_in": ups.Fluent("reach_in", b, c=box),
            "reach_on": ups.Fluent("reach_on", b, x=item),
            "boxable": ups.Fluent("boxable", b, x=item),
        }
        self.fluents = f
        self.actions = self._actions(ups, f, item, box)
        # Greedy best-first search with the FF heuristic: satisficing, and the fastest of
        # pyperplan's searches on these problems (the plans came out as short as A*'s).
        self.engine = ups.OneshotPlanner(name="pyperplan", params={"search": "gbf", "heuristic": "hff"})

    @classmethod
    def get(cls) -> _Domain:
        with cls._lock:
            if cls._instance is None:
                cls._instance = cls()
            return cls._instance

    @staticmethod
    def _actions(ups: Any, f: dict[str, Any], item: Any, box: Any) -> list[Any]:
        def grab(action: Any, x: Any) -> None:
            action.add_precondition(f["active"]())
            action.add_precondition(f["hand_free"]())
            action.add_precondition(f["clear"](x))
            action.add_precondition(f["free"](x))
            action.add_effect(f["holding"](x), True)
            action.add_effect(f["moved"](x), True)
            action.add_effect(f["hand_free"](), False)
            action.add_effect(f["down"](x), False)

        def release(action: Any, x: Any) -> None:
            action.add_precondition(f["active"]())
            action.add_precondition(f["holding"](x))
            action.add_effect(f["holding"](x), False)
            action.add_effect(f["hand_free"](), True)
            action.add_effect(f["down"](x), True)

        pick_table = ups.InstantaneousAction("pick_table", x=item)
        x = pick_table.parameter("x")
        grab(pick_table, x)
        pick_table.add_precondition(f["on_table"](x))
        pick_table.add_effect(f["on_table"](x), False)

        pick_from = ups.InstantaneousAction("pick_from", x=item, y=item)
        x, y = pick_from.parameter("x"), pick_from.parameter("y")
        grab(pick_from, x)
        pick_from.add_precondition(f["on"](x, y))
        pick_from.add_effect(f["on"](x, y), False)
        pick_from.add_effect(f["clear"](y), True)

        # Taking out of / putting into a container moves its room one level: full <-> one <-> two.
        levels = (("full", "room_one"), ("room_one", "room_two"))
        boxed: list[Any] = []
        for index, (before, after) in enumerate(levels):
            pick_out = ups.InstantaneousAction(f"pick_out_{index}", x=item, c=box)
            x, c = pick_out.parameter("x"), pick_out.parameter("c")
            grab(pick_out, x)
            pick_out.add_precondition(f["inside"](x, c))
            pick_out.add_precondition(f[before](c))
            pick_out.add_effect(f["inside"](x, c), False)
            pick_out.add_effect(f[before](c), False)
            pick_out.add_effect(f[after](c), True)
            place_in = ups.InstantaneousAction(f"place_in_{index}", x=item, c=box)
            x, c = place_in.parameter("x"), place_in.parameter("c")
            release(place_in, x)
            place_in.add_precondition(f["reach_in"](c))
            place_in.add_precondition(f["boxable"](x))
            place_in.add_precondition(f["accepts"](c))
            place_in.add_precondition(f[after](c))
            place_in.add_effect(f[after](c), False)
            place_in.add_effect(f[before](c), True)
            place_in.add_effect(f["inside"](x, c), True)
            boxed += [pick_out, place_in]

        place_on = ups.InstantaneousAction("place_on", x=item, y=item)
        x, y = place_on.parameter("x"), place_on.parameter("y")
        release(place_on, x)
        place_on.add_precondition(f["reach_on"](y))
        place_on.add_precondition(f["clear"](y))
        place_on.add_precondition(f["down"](y))
        place_on.add_effect(f["on"](x, y), True)
        place_on.add_effect(f["clear"](y), False)

        open_drawer = ups.InstantaneousAction("open_drawer", c=box)
        c = open_drawer.parameter("c")
        open_drawer.add_precondition(f["active"]())
        open_drawer.add_precondition(f["hand_free"]())
        open_drawer.add_precondition(f["drawer"](c))
        open_drawer.add_effect(f["open"](c), True)
        open_drawer.add_effect(f["accepts"](c), True)

        hand_over = ups.InstantaneousAction("hand_over", x=item)
        x = hand_over.parameter("x")
        hand_over.add_precondition(f["active"]())
        hand_over.add_precondition(f["holding"](x))
        hand_over.add_effect(f["handed"](x), True)
        hand_over.add_effect(f["active"](), False)  # nothing follows the hand-over

        return [pick_table, pick_from, *boxed, place_on, open_drawer, hand_over]


def _add_order(problem: Any, domain: _Domain, order: Constraints, items: dict[str, Any], boxes: dict[str, Any]) -> None:
    """Initial values of the ordering fluents, and one bookkeeping action per condition of
    *order* (it makes the pick or place possible once the blockers have moved)."""
    ups, f = domain.ups, domain.fluents
    init = problem.set_initial_value
    for marker_id, obj in items.items():
        init(f["moved"](obj), marker_id in order.moved)
        init(f["boxable"](obj), marker_id not in order.stack_only)
    waits: list[tuple[str, Any, frozenset[str]]] = []
    for marker_id, obj in items.items():
        pick = order.pick.get(marker_id, frozenset()) - order.moved
        place = order.place.get(marker_id, frozenset()) - order.moved
        init(f["free"](obj), not pick)
        init(f["reach_on"](obj), not place)
        if pick:
            waits.append((f"unblock_pick_m{marker_id}", f["free"](obj), pick))
        if place:
            waits.append((f"unblock_on_m{marker_id}", f["reach_on"](obj), place))
    for marker_id, obj in boxes.items():
        place = order.place.get(marker_id, frozenset()) - order.moved
        init(f["reach_in"](obj), not place)
        if place:
            waits.append((f"unblock_in_m{marker_id}", f["reach_in"](obj), place))
    for name, effect, blockers in waits:
        action = ups.InstantaneousAction(name)
        for blocker in sorted(blockers):
            if blocker not in items:
                raise SymbolicPlanningError(f"the order names marker {blocker}, which is not an item of the problem")
            action.add_precondition(f["moved"](items[blocker]))
        action.add_effect(effect, True)
        problem.add_action(action)


def warm_up() -> None:
    """Import unified-planning and create the engine now (about a second, once per process)."""
    _Domain.get()


def solve(
    environment: Environment, goals: list[Atom], scope: Scope, order: Constraints | None = None
) -> list[Step] | None:
    """A plan reaching every goal atom from *environment*, over the objects in *scope*,
    keeping *order*; None when there is none."""
    for atom in goals:
        if atom.name not in ATOM_NAMES:
            raise SymbolicPlanningError(f"unknown goal atom {atom.name}; known: {', '.join(ATOM_NAMES)}")
    domain = _Domain.get()
    ups, f = domain.ups, domain.fluents
    by_id = {o.marker_id: o for o in environment.objects if o.marker_id is not None}
    support = _supports(environment, by_id)
    problem = ups.Problem("tabletop")
    for fluent in f.values():
        problem.add_fluent(fluent, default_initial_value=False)
    problem.add_actions(domain.actions)
    items = {m: ups.Object(f"m{m}", domain.types["item"]) for m in scope.items}
    boxes = {m: ups.Object(f"m{m}", domain.types["container"]) for m in scope.containers}
    problem.add_objects([*items.values(), *boxes.values()])
    init = problem.set_initial_value
    init(f["active"](), True)
    hand_free = True
    for marker_id, obj in items.items():
        entity = by_id[marker_id]
        state = environment.object_states.get(str(entity))
        under = support.get(marker_id)
        if state is not None and state.kind is StateKind.INSIDE_HAND:
            init(f["holding"](obj), True)
            hand_free = False
            continue
        init(f["down"](obj), True)
        if under is not None and under in items:
            init(f["on"](obj, items[under]), True)
        elif under is not None and under in boxes:
            init(f["inside"](obj, boxes[under]), True)
        else:
            init(f["on_table"](obj), True)
        if not any(other == marker_id for other in support.values()):
            init(f["clear"](obj), True)
    init(f["hand_free"](), hand_free)
    _add_order(problem, domain, order or Constraints(), items, boxes)
    for marker_id, obj in boxes.items():
        entity = by_id[marker_id]
        room = capacity(entity) or 0
        state = environment.object_states.get(str(entity))
        is_drawer = entity.kind == "fuse_holder"
        is_open = state is not None and state.kind is StateKind.OPEN
        if is_drawer:
            init(f["drawer"](obj), True)
            init(f["open"](obj), is_open)
        init(f["accepts"](obj), not is_drawer or is_open)
        taken = sum(1 for under in support.values() if under == marker_id)
        level = ("full", "room_one", "room_two")[max(0, min(2, room - taken))]
        init(f[level](obj), True)
    objects = {**items, **boxes}
    for atom in goals:
        args = []
        for marker_id in atom.args:
            if marker_id not in objects:
                raise SymbolicPlanningError(
                    f"goal {atom.name}{atom.args} names marker {marker_id}, which is outside the problem"
                )
            args.append(objects[marker_id])
        problem.add_goal(f[atom.name](*args))
    result = domain.engine.solve(problem)
    if result.status not in domain.solved or result.plan is None:
        return None
    steps: list[Step] = []
    for action in result.plan.actions:
        name = action.action.name
        params = tuple(str(p.object().name)[1:] for p in action.actual_parameters)
        if name.startswith("pick"):
            steps.append(Step("pick", (params[0],)))
        elif name.startswith("place"):
            steps.append(Step("place", (params[0], params[1])))
        elif name == "open_drawer":
            steps.append(Step("opendrawer", (params[0],)))
        elif name == "hand_over":
            steps.append(Step("hand_over", (params[0],)))
    return steps

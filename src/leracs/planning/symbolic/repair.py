"""Room for the hand: a grounded plan made again until every pick and place can lower the hand.

:func:`leracs.planning.symbolic.hand.first_blocked` finds the first step whose descent a
tall neighbour stops. :class:`Repair` then changes what the next planning round keeps to,
in this order: the neighbour goes first (when the goal moves it anyway), the object is
pushed clear of it just before its pick, or the neighbour is moved out of the way (onto an
object the goal leaves alone, else into a case). Hints from feedback (:class:`PlanHints`)
seed the order.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

from leracs.planning import forward
from leracs.planning.goal import GoalLiteral, Inside, OnTop
from leracs.planning.symbolic import geometry, hand, pddl, wording
from leracs.planning.symbolic.facts import distance_between, hidden_ids, push_call, state_target
from leracs.planning.symbolic.references import describe_id
from leracs.robot.calls import Call
from leracs.robot.markers import MarkerMap
from leracs.robot.symbolic import capacity, is_graspable
from leracs.scene.environment import Environment


@dataclass(frozen=True)
class PlanHints:
    """What feedback taught about a goal: what to move before an object is picked
    (``pick_after``) or anything is put onto or into a target (``place_after``), because
    the arm was blocked there, and step sequences the user turned down (``avoid``); and
    where push targets stood when the goal was first planned (``spots``, x/y in m, robot
    base frame), which a plan made again after someone moved a target keeps."""

    pick_after: dict[str, frozenset[str]] = field(default_factory=dict)
    place_after: dict[str, frozenset[str]] = field(default_factory=dict)
    avoid: frozenset[tuple[str, ...]] = frozenset()
    spots: dict[str, tuple[float, float]] = field(default_factory=dict)


#: At most this many times a grounded goal is planned again to make room for the hand.
MAX_REPAIRS = 4
#: How far an object may be pushed clear of a tall neighbour before it is picked (pushes).
CLEAR_PUSHES = 3


#: How far a tower built to clear the way must stand from the object it clears (m): the
#: open hand reaches about 11 cm along its finger axis, plus half a block.
SUPPORT_CLEARANCE_M = 0.14


class Repair:
    """What a grounded plan keeps to give the hand room: an order, pushes, notes."""

    def __init__(
        self, literals: Sequence[GoalLiteral], environment: Environment, markers: MarkerMap | None, hints: PlanHints
    ) -> None:
        self.environment = environment
        self.markers = markers or {}
        self.hidden = hidden_ids(environment, markers)
        held = environment.held()
        self.held = held.marker_id if held is not None else None
        self.movers = {lit.object[0] for lit in literals if isinstance(lit, Inside | OnTop)}
        self.involved = {m for lit in literals for ids in lit.slots().values() for m in ids}
        self.pick: dict[str, frozenset[str]] = known_hints(hints.pick_after, environment, literals)
        self.place: dict[str, frozenset[str]] = known_hints(hints.place_after, environment, literals)
        self.stack_only: frozenset[str] = frozenset()
        self.extra: frozenset[str] = frozenset()
        self.pushes: dict[str, tuple[str, ...]] = {}
        self.notes: list[str] = []
        self.tried: set[tuple[str, str]] = set()
        # Hinted blockers the goal does not move go out of the way onto free objects first.
        aside = sorted({b for table in (self.pick, self.place) for v in table.values() for b in v} - self.movers)
        if aside:
            self.stack_only = frozenset(aside)
            self.extra = self._supports(aside, sorted({k for table in (self.pick, self.place) for k in table}))

    def order(self) -> pddl.Constraints:
        return pddl.Constraints(
            dict(self.pick), dict(self.place), stack_only=self.stack_only, extra=self.extra, hidden=self.hidden
        )

    def relax(self) -> bool:
        """Let the objects moved out of the way go into cases too (no free object to stack
        them on); False when they could already."""
        if not self.stack_only:
            return False
        self.stack_only = frozenset()
        return True

    def with_pushes(self, calls: list[Call]) -> list[Call]:
        """*calls* with each object pushed clear (:attr:`pushes`) just before its first pick."""
        out = list(calls)
        for x, directions in self.pushes.items():
            index = next((i for i, c in enumerate(out) if c.name == "pick" and c.args[:1] == (x,)), None)
            if index is None or index < 2 or out[index - 2] != Call("move_to_marker", (x,)):
                continue
            out[index - 2 : index - 2] = push_call(x, directions)
        return out

    def _supports(self, blockers: Sequence[str], freed: Sequence[str]) -> frozenset[str]:
        """A few objects on the table, not part of the goal, to stack *blockers* on (nearest
        first); none so near one of *freed* (the objects they are moved away from) that the
        tower would stand in the hand's way in turn."""
        if not blockers:
            return frozenset()
        env = self.environment
        under = {state_target(env, o.marker_id or "") for o in env.objects}
        free = [
            o.marker_id
            for o in env.objects
            if o.marker_id is not None
            and o.marker_id in self.markers
            and is_graspable(o)
            and o.marker_id not in self.involved
            and o.marker_id not in blockers
            and o.marker_id not in under
            and state_target(env, o.marker_id) is None
            and env.held() != o
            and all(distance_between(self.markers, o.marker_id, f) > SUPPORT_CLEARANCE_M for f in freed)
        ]
        near = sorted(free, key=lambda m: min(distance_between(self.markers, m, b) for b in blockers))
        return frozenset(near[:3])

    def fix(self, blocked: hand.Blocked, calls: list[Call], make_way: list[GoalLiteral]) -> bool:
        """Change the order or the pushes so that *blocked* goes free; False when nothing is left to try."""
        env = self.environment
        key = blocked.marker_id
        movable = [b for b in blocked.blockers if b != key and (e := env.by_marker(b)) is not None and is_graspable(e)]
        all_movable = len(movable) == len(blocked.blockers)
        movers = self.movers | {lit.object[0] for lit in make_way if isinstance(lit, Inside | OnTop)}
        picking = blocked.call.name == "pick"
        table = self.pick if picking else self.place
        names, what = _names(blocked.blockers, env), describe_id(key, env)
        they = _verb(blocked.blockers, "it stands", "they stand")
        if all_movable and set(movable) <= movers and ("order", key) not in self.tried:
            self.tried.add(("order", key))
            table[key] = table.get(key, frozenset()) | frozenset(movable)
            goes = _verb(movable, "goes", "go")
            self.notes.append(f"{names} {goes} first: {they} too close to {what} for the gripper")
            return True
        if picking and ("push", key) not in self.tried:
            self.tried.add(("push", key))
            directions = self._clear_push(blocked, calls)
            if directions is not None:
                self.pushes[key] = self.pushes.get(key, ()) + directions
                self.notes.append(
                    f"I first push {what} {wording.pushes_in_words(directions)}, so that the gripper "
                    f"clears {names} when it reaches down"
                )
                return True
        if picking and blocked.across and ("move", key) not in self.tried:
            # A neighbour touching the object blocks its own pick as well; a tall one further
            # off, in the way of the other grasp, is the one to move (the robot then turns
            # the hand away from the near one).
            across = [b for b in blocked.across if b != key and (e := env.by_marker(b)) is not None and is_graspable(e)]
            if len(across) == len(blocked.across) and self._nearest_m(key, across) > self._nearest_m(
                key, blocked.blockers
            ):
                movable, all_movable = across, True
                names, they = _names(tuple(across), env), _verb(across, "it stands", "they stand")
        if all_movable and ("move", key) not in self.tried:
            self.tried.add(("move", key))
            table[key] = table.get(key, frozenset()) | frozenset(movable)
            aside = [b for b in movable if b not in movers]
            # Out of the way onto an object the goal leaves alone, rather than into a case.
            self.stack_only |= frozenset(aside)
            self.extra |= self._supports(aside, [key])
            self.notes.append(f"I first move {names} out of the way: {they} too close to {what} for the gripper")
            return True
        return False

    def _nearest_m(self, key: str, others: Sequence[str]) -> float:
        return min((distance_between(self.markers, key, b) for b in others if b in self.markers), default=0.0)

    def _clear_push(self, blocked: hand.Blocked, calls: list[Call]) -> tuple[str, ...] | None:
        """The fewest pushes after which the hand can reach down to the blocked object."""
        x = blocked.marker_id
        start = blocked.index - 2 if blocked.index >= 2 and calls[blocked.index - 2].name == "move_to_marker" else 0
        world = forward.predict(calls[:start], self.markers, self.held)
        if x not in world.markers or not world.on_table(x):
            return None
        info = world.markers[x]
        space = geometry.PushSpace(info, info.position_m[:2], world.obstacles(exclude=[x]))
        for option in sorted(space.reachable(CLEAR_PUSHES), key=lambda p: len(p.directions)):
            moved = world.copy()
            for call in push_call(x, option.directions):
                moved.apply(call)
            if not hand.pick_blockers(moved, x):
                return option.directions
        return None

    def why(self, blocked: hand.Blocked) -> str:
        """Why the plan cannot give the hand room, in words for the user."""
        env = self.environment
        target = env.by_marker(blocked.marker_id)
        what = describe_id(blocked.marker_id, env)
        if blocked.call.name == "pick":
            where = f"down to {what}"
        else:
            where = f"{'into' if target is not None and capacity(target) is not None else 'onto'} {what}"
        stand = _verb(blocked.blockers, "stands", "stand")
        return f"I cannot lower the gripper {where}: {_names(blocked.blockers, env)} {stand} in the way"


def known_hints(
    table: dict[str, frozenset[str]], environment: Environment, literals: Sequence[GoalLiteral]
) -> dict[str, frozenset[str]]:
    """The hints of *table* about objects this grounding involves, with movable blockers only."""
    involved = {m for lit in literals for ids in lit.slots().values() for m in ids}
    out: dict[str, frozenset[str]] = {}
    for key, blockers in table.items():
        movable = frozenset(
            b for b in blockers if b != key and (e := environment.by_marker(b)) is not None and is_graspable(e)
        )
        if key in involved and movable:
            out[key] = movable
    return out


def _names(ids: Sequence[str], environment: Environment) -> str:
    return " and ".join(describe_id(m, environment) for m in ids)


def _verb(ids: Sequence[str], one: str, many: str) -> str:
    """*one* ("stands") for a single object, *many* ("stand") for several."""
    return one if len(ids) == 1 else many

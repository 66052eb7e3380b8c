"""The thesis's scenarios (Tables 2 and 3, plus the App. 9 case) and their goal predicates.

Each :class:`Scenario` has a textual instruction (the system-validation experiment), a
goal instruction (what the AI persona is asked to achieve), a task type (a-e, thesis
Table 1) and a specificity, and two predicates: ``textual_goal`` for the textual
instruction and ``goal`` for the goal instruction. They differ only for simple scenario 7
("Sort the blue block in the red case" vs "... in the case of its own color").

A predicate is judged on a :class:`WorldOutcome`: the final Environment, final and
initial marker positions (robot base frame, m; marker centres as ``all_update()`` stores
them) and what is held out at the hand-over pose. The scenarios are package data
(``data/scenarios.json``); the predicates are typed models read from it.
"""

from __future__ import annotations

import json
from functools import cache
from importlib import resources
from typing import Annotated, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from leracs.errors import LeracsError, UsageError
from leracs.planning.plan import TaskPlan
from leracs.robot.markers import MarkerMap
from leracs.scene.entities import Entity, StateKind
from leracs.scene.environment import Environment

Position = tuple[float, float, float]


class ScenarioError(LeracsError):
    """The scenario data cannot be read."""


class WorldOutcome(BaseModel):
    """What the world looks like after a trial."""

    model_config = ConfigDict(frozen=True)

    environment: Environment = Field(description="the final symbolic environment")
    positions_m: dict[str, Position] = Field(
        default_factory=dict, description="final marker centre by marker id, base frame (m)"
    )
    initial_positions_m: dict[str, Position] = Field(
        default_factory=dict, description="marker centres when the trial started (m)"
    )
    handed: str | None = Field(default=None, description="marker id held out at the hand-over pose")


class Verdict(BaseModel):
    """Whether a predicate holds, and why (or why not) in one line."""

    model_config = ConfigDict(frozen=True)

    ok: bool
    reason: str

    def __bool__(self) -> bool:
        return self.ok


class Selector(BaseModel):
    """Which objects a predicate is about: any of *kinds*, of *colour*, or one marker id."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    kinds: list[str] = Field(default_factory=list, description='entity kinds, e.g. ["cube"]; empty: any')
    colour: str | None = None
    marker_id: str | None = None

    def matches(self, entity: Entity) -> bool:
        if self.marker_id is not None and entity.marker_id != self.marker_id:
            return False
        if self.kinds and entity.kind not in self.kinds:
            return False
        return self.colour is None or entity.colour == self.colour

    def pick(self, environment: Environment) -> list[Entity]:
        return [o for o in environment.objects if o.marker_id is not None and self.matches(o)]

    def __str__(self) -> str:
        words = [self.colour or "", "/".join(self.kinds) or "object"]
        text = " ".join(w for w in words if w)
        return f"{text} {self.marker_id}" if self.marker_id else text


# ---- helpers ------------------------------------------------------------------------------
def _container_of(outcome: WorldOutcome, entity: Entity) -> Entity | None:
    state = outcome.environment.object_states.get(str(entity))
    if state is None or state.target is None:
        return None
    if state.kind not in (StateKind.INSIDE_SOMETHING, StateKind.ON_SOMETHING):
        return None
    target = state.target
    return target if target.kind in ("case", "fuse_holder") else None


def _support_of(outcome: WorldOutcome, entity: Entity) -> Entity | None:
    state = outcome.environment.object_states.get(str(entity))
    if state is None or state.kind is not StateKind.ON_SOMETHING:
        return None
    return state.target


def _on_table(environment: Environment, entity: Entity) -> bool:
    state = environment.object_states.get(str(entity))
    return (
        state is not None
        and state.kind is StateKind.ON_SOMETHING
        and state.target is not None
        and (state.target.name == "table")
    )


def _xy(positions: dict[str, Position], marker_id: str | None) -> np.ndarray | None:
    if marker_id is None or marker_id not in positions:
        return None
    return np.asarray(positions[marker_id][:2], float)


#: How far (m) an object's centre may be from its container's centre and still be inside.
INSIDE_RADIUS_M = 0.075
#: How far (m) a tower's top may be off its base, sideways.
TOWER_OFFSET_M = 0.03


def _physically_inside(outcome: WorldOutcome, item: Entity, box: Entity) -> bool:
    a, b = _xy(outcome.positions_m, item.marker_id), _xy(outcome.positions_m, box.marker_id)
    if a is None or b is None:
        return True  # no positions: the symbolic state decides
    return float(np.linalg.norm(a - b)) <= INSIDE_RADIUS_M


def _is_inside(outcome: WorldOutcome, item: Entity, boxes: list[Entity]) -> Entity | None:
    box = _container_of(outcome, item)
    if box is not None and box in boxes and _physically_inside(outcome, item, box):
        return box
    return None


# ---- predicates ---------------------------------------------------------------------------
class _Predicate(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")

    def unreachable(self, environment: Environment) -> str:
        """Why no plan of the thesis's primitives can reach this goal from *environment*
        (the true start), or ``""`` where one may."""
        return ""


class _ObjectsAndContainers(_Predicate):
    """A predicate about the selected objects and the selected containers they go into."""

    object: Selector
    container: Selector


class HandedOver(_Predicate):
    """One of the selected objects is held out at the hand-over pose."""

    type: Literal["handed_over"] = "handed_over"
    object: Selector

    def check(self, outcome: WorldOutcome) -> Verdict:
        env = outcome.environment
        chosen = self.object.pick(env)
        handed = env.by_marker(outcome.handed) if outcome.handed is not None else None
        if handed is None:
            return Verdict(ok=False, reason="nothing is held out at the hand-over pose")
        if handed not in chosen:
            return Verdict(ok=False, reason=f"{handed} is handed over, not a {self.object}")
        state = env.state_of(handed)
        if state is not None and state.kind is not StateKind.INSIDE_HAND:
            return Verdict(ok=False, reason=f"{handed} is {state}, not in the hand")
        return Verdict(ok=True, reason=f"{handed} is handed over")


class Inside(_ObjectsAndContainers):
    """The selected objects (all, or any one) stand inside one of the selected containers."""

    type: Literal["inside"] = "inside"
    quantifier: Literal["all", "any"] = "all"

    def check(self, outcome: WorldOutcome) -> Verdict:
        env = outcome.environment
        items, boxes = self.object.pick(env), self.container.pick(env)
        if not items:
            return Verdict(ok=False, reason=f"there is no {self.object}")
        inside = [i for i in items if _is_inside(outcome, i, boxes) is not None]
        ok = bool(inside) if self.quantifier == "any" else len(inside) == len(items)
        if ok:
            return Verdict(ok=True, reason=", ".join(str(i) for i in inside) + f" in a {self.container}")
        missing = [str(i) for i in items if i not in inside]
        return Verdict(ok=False, reason=f"{', '.join(missing)} not inside a {self.container}")


class Tower(_Predicate):
    """One selected object stands on top of another (different) selected object."""

    type: Literal["tower"] = "tower"
    top: Selector
    bottom: Selector

    def check(self, outcome: WorldOutcome) -> Verdict:
        env = outcome.environment
        for top in self.top.pick(env):
            base = _support_of(outcome, top)
            if base is None or base == top or not self.bottom.matches(base):
                continue
            a, b = _xy(outcome.positions_m, top.marker_id), _xy(outcome.positions_m, base.marker_id)
            if a is not None and b is not None:
                za, zb = outcome.positions_m[top.marker_id or ""][2], outcome.positions_m[base.marker_id or ""][2]
                if float(np.linalg.norm(a - b)) > TOWER_OFFSET_M or za <= zb:
                    continue
            return Verdict(ok=True, reason=f"{top} stands on {base}")
        return Verdict(ok=False, reason=f"no {self.top} stands on a {self.bottom}")


class InPlaceOf(_Predicate):
    """A selected object stands on the table where a different selected object stood.

    *tolerance_m* bounds the offset along x and along y: pushes move 5 cm each, so a
    planner can land within 2.5 cm per axis; the rest is execution error.
    """

    type: Literal["in_place_of"] = "in_place_of"
    object: Selector
    target: Selector
    tolerance_m: float = 0.03

    def unreachable(self, environment: Environment) -> str:
        """Only a push moves an object to a spot on the table, and only an object that
        stands on the table can be pushed there; no primitive puts an object back on the
        table. So some mover and some other target must both stand on the table at the start."""
        on_table = [o for o in environment.objects if _on_table(environment, o)]
        movers = [o for o in self.object.pick(environment) if o in on_table]
        targets = [o for o in self.target.pick(environment) if o in on_table]
        if any(m != t for m in movers for t in targets):
            return ""
        return (
            f"no {self.object} stands on the table together with a different {self.target}; "
            "only an object on the table can be pushed, and only to a spot on the table"
        )

    def check(self, outcome: WorldOutcome) -> Verdict:
        env = outcome.environment
        best = (np.inf, "")
        for mover in self.object.pick(env):
            support = _support_of(outcome, mover)
            if support is None or support.name != "table":
                continue
            end = _xy(outcome.positions_m, mover.marker_id)
            for target in self.target.pick(env):
                start = _xy(outcome.initial_positions_m, target.marker_id)
                if target == mover or end is None or start is None:
                    continue
                offset = float(np.max(np.abs(end - start)))
                if offset <= self.tolerance_m:
                    return Verdict(ok=True, reason=f"{mover} stands {offset * 100:.1f} cm from where {target} stood")
                if offset < best[0]:
                    best = (offset, f"{mover} is {offset * 100:.1f} cm from where {target} stood")
        return Verdict(ok=False, reason=best[1] or f"no {self.object} stands on the table where a {self.target} stood")


class SortedByColour(_ObjectsAndContainers):
    """Each selected object whose colour matches a container is in that container; with
    *only*, the others are in no container. The thesis's goal of "Sort the blocks in the
    cases by color" (Tables 2-3, scenario 5) asks nothing of the others ("Only the blocks
    with the colors of the cases need to be standing in the corresponding cases"), so
    *only* is off by default."""

    type: Literal["sorted_by_colour"] = "sorted_by_colour"
    only: bool = False

    def check(self, outcome: WorldOutcome) -> Verdict:
        env = outcome.environment
        boxes = self.container.pick(env)
        matched = 0
        for item in self.object.pick(env):
            same = [b for b in boxes if b.colour is not None and b.colour == item.colour]
            if same:
                matched += 1
                if _is_inside(outcome, item, same) is None:
                    return Verdict(ok=False, reason=f"{item} is not in the {item.colour} case")
            elif self.only and _container_of(outcome, item) is not None:
                return Verdict(ok=False, reason=f"{item} has no case of its colour but is in one")
        if not matched:
            return Verdict(ok=False, reason=f"no {self.object} has the colour of a {self.container}")
        return Verdict(ok=True, reason=f"{matched} object(s) sorted by colour")


class SeparateContainers(_ObjectsAndContainers):
    """Every selected object stands in a selected container, each in a different one."""

    type: Literal["separate_containers"] = "separate_containers"

    def check(self, outcome: WorldOutcome) -> Verdict:
        env = outcome.environment
        boxes = self.container.pick(env)
        used: dict[str, Entity] = {}
        for item in self.object.pick(env):
            box = _is_inside(outcome, item, boxes)
            if box is None:
                return Verdict(ok=False, reason=f"{item} is not inside a {self.container}")
            if str(box) in used:
                return Verdict(ok=False, reason=f"{item} shares {box} with {used[str(box)]}")
            used[str(box)] = item
        return Verdict(ok=True, reason=f"{len(used)} object(s) each in a separate container")


class DrawerOpen(_Predicate):
    """Every selected fuse holder is open."""

    type: Literal["drawer_open"] = "drawer_open"
    holder: Selector

    def check(self, outcome: WorldOutcome) -> Verdict:
        env = outcome.environment
        holders = self.holder.pick(env)
        if not holders:
            return Verdict(ok=False, reason=f"there is no {self.holder}")
        closed = [h for h in holders if (s := env.state_of(h)) is None or s.kind is not StateKind.OPEN]
        if closed:
            return Verdict(ok=False, reason=", ".join(str(h) for h in closed) + " not open")
        return Verdict(ok=True, reason=f"{len(holders)} holder(s) open")


class AllOf(_Predicate):
    """Every part holds."""

    type: Literal["all_of"] = "all_of"
    parts: list[Predicate]

    def unreachable(self, environment: Environment) -> str:
        return next((why for part in self.parts if (why := part.unreachable(environment))), "")

    def check(self, outcome: WorldOutcome) -> Verdict:
        reasons = []
        for part in self.parts:
            verdict = part.check(outcome)
            if not verdict.ok:
                return verdict
            reasons.append(verdict.reason)
        return Verdict(ok=True, reason="; ".join(reasons))


Predicate = Annotated[
    HandedOver | Inside | Tower | InPlaceOf | SortedByColour | SeparateContainers | DrawerOpen | AllOf,
    Field(discriminator="type"),
]
AllOf.model_rebuild()


# ---- scenarios ----------------------------------------------------------------------------
class Scenario(BaseModel):
    """One row of thesis Table 2 or 3 (or the App. 9 case), with its two goal predicates."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    setting: str
    number: int = Field(ge=1)
    textual_instruction: str
    goal_instruction: str
    task_type: Literal["a", "b", "c", "d", "e"] | None = None
    specificity: Literal["general", "scene_specific", "case"]
    textual_goal: Predicate = Field(description="judges the textual instruction (validation experiment)")
    goal: Predicate = Field(description="judges the goal instruction (persona experiment)")

    @property
    def key(self) -> str:
        return f"{self.setting}/{self.number}"


class _ScenarioFile(BaseModel):
    source: str = ""
    scenarios: list[Scenario]


@cache
def load_scenarios() -> tuple[Scenario, ...]:
    """Every scenario, in file order (simple 1-10, complex 1-10, fuse_rack 1)."""
    try:
        text = resources.files("leracs.experiments").joinpath("data/scenarios.json").read_text("utf-8")
        return tuple(_ScenarioFile.model_validate(json.loads(text)).scenarios)
    except (OSError, ValueError) as exc:
        raise ScenarioError(f"cannot read the scenario data: {exc}") from None


def scenarios(setting: str | None = None) -> list[Scenario]:
    """The scenarios of *setting* (all when None)."""
    rows = [s for s in load_scenarios() if setting is None or s.setting == setting]
    if setting is not None and not rows:
        known = sorted({s.setting for s in load_scenarios()})
        raise UsageError(f"no scenarios for setting {setting!r}; settings: {', '.join(known)}")
    return rows


def scenario(setting: str, number: int) -> Scenario:
    """Scenario *number* of *setting*; a bad pair is a :class:`UsageError`."""
    for row in scenarios(setting):
        if row.number == number:
            return row
    numbers = ", ".join(str(s.number) for s in scenarios(setting))
    raise UsageError(f"no scenario {number} in {setting}; scenarios: {numbers}")


def positions_of(markers: MarkerMap) -> dict[str, Position]:
    """Marker centres as plain tuples (m)."""
    return {key: (float(v.position_m[0]), float(v.position_m[1]), float(v.position_m[2])) for key, v in markers.items()}


def predicted_outcome(plan: TaskPlan, markers: MarkerMap) -> WorldOutcome:
    """The outcome *plan* predicts from *markers* (the marker map at its start): its
    environment_after, the nominal marker positions after its calls (see
    :func:`leracs.planning.forward.predict_plan`) and what it hands over."""
    from leracs.planning.forward import predict_plan

    world = predict_plan(plan, markers)
    steps = plan.task_cohesion.task_sequence
    handed = world.handed if steps and steps[-1].startswith("hand_over") else None
    return WorldOutcome(
        environment=plan.environment_after,
        positions_m=positions_of(world.markers),
        initial_positions_m=positions_of(markers),
        handed=handed,
    )

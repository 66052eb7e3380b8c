"""The ``symbolic`` planner: instruction -> goal -> PDDL plan + pushes -> verified TaskPlan.

1. :func:`~leracs.planning.symbolic.language.read_instruction` reads the instruction into a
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

Every plan carries what it was made for (:class:`~leracs.planning.goal.Intent`: the goal,
the instruction, the hints from feedback), so that ``revise`` reads feedback as a change
to that goal (:mod:`feedback`), in this process or after the plan was stored and read back.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

from leracs.planning.goal import Goal, GoalLiteral, Intent, Spots
from leracs.planning.plan import TaskCohesion, TaskPlan
from leracs.planning.symbolic import goal_edits, pddl, wording
from leracs.planning.symbolic.grounding import OfflinePlanError, UnseenMarkerError, groundings
from leracs.planning.symbolic.language import Understanding, read_instruction
from leracs.planning.symbolic.repair import PlanHints
from leracs.planning.symbolic.solving import plan_calls, plan_grounded
from leracs.robot.calls import Call
from leracs.robot.dryrun import dry_run
from leracs.robot.markers import MarkerMap
from leracs.robot.primitives import REGISTRY
from leracs.scene.environment import Environment

if TYPE_CHECKING:
    from leracs.planning.dialogue_state import DialogueState, Reading, TurnContext
    from leracs.planning.registry import PlannerOptions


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
    parsed = [REGISTRY.validate(call) for call in calls]
    result = dry_run(parsed, environment, REGISTRY)
    if not result.ok:
        raise OfflinePlanError(f"the plan failed its own check: {result.issues[0]}")
    after = result.environment_after
    assert after is not None
    return TaskPlan(
        task_cohesion=TaskCohesion(
            task_sequence=[str(call) for call in parsed],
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
    intent: Intent | None = None,
) -> TaskPlan:
    """The TaskPlan for a parsed instruction: a verified plan, or a question; made for
    *intent* (by default: the understood goal and *instruction*)."""
    goal = understanding.goal
    made_for = intent if intent is not None else Intent(goal=goal, instruction=instruction)
    return _plan_understanding(understanding, environment, markers, instruction, hints).with_intent(made_for)


def _plan_understanding(
    understanding: Understanding,
    environment: Environment,
    markers: MarkerMap | None,
    instruction: str,
    hints: PlanHints | None,
) -> TaskPlan:
    if understanding.questions:
        return question_plan(environment, instruction.strip(), _sentence(understanding.questions))
    goal = understanding.goal
    try:
        result = plan_calls(goal, environment, markers, hints)
    except UnseenMarkerError as exc:
        return question_plan(environment, instruction.strip() or goal.summary, _sentence([str(exc)]))
    except OfflinePlanError as exc:
        return question_plan(
            environment,
            instruction.strip() or goal.summary,
            _sentence([str(exc), *understanding.refusals]) + " What should I do instead?",
        )
    summary = wording.summary(result.literals, environment)
    if goal.summary:
        summary = goal.summary
    summary = _sentence([summary, *understanding.notes, *result.notes])
    question = ""
    if understanding.refusals:
        question = _sentence(understanding.refusals) + " Is the rest of the plan what you want?"
    return task_plan(result.calls, environment, summary, question, result.literals + result.make_way)


def plan_from_goal(
    goal: Goal, environment: Environment, markers: MarkerMap | None = None, hints: PlanHints | None = None
) -> TaskPlan:
    """LLM+P: plan a goal an LLM filled in (see :func:`goal_json_schema`); a question when
    the goal names unknown objects or cannot be reached."""
    if goal.question.strip():
        plan = question_plan(environment, goal.summary, goal.question.strip())
        return plan.with_intent(Intent(goal=goal, instruction=goal.summary))
    return plan_understanding(Understanding(goal=goal), environment, markers, goal.summary, hints)


class SymbolicPlanner:
    """The symbolic planner, registered as ``symbolic``: no LLM, no network, no GPU.

    It keeps no state: each plan carries its :class:`~leracs.planning.goal.Intent`, and
    :meth:`revise` reads the user's feedback as a change to the goal of the plan it is given.
    """

    name = "symbolic"

    def plan(self, instruction: str, environment: Environment, markers: MarkerMap | None = None) -> TaskPlan:
        """A verified TaskPlan for *instruction*, or one whose ``question`` asks the user."""
        understanding = read_instruction(instruction, environment, markers)
        return plan_understanding(understanding, environment, markers, instruction)

    def plan_goal(
        self, goal: Goal, environment: Environment, markers: MarkerMap | None = None, spots: Spots | None = None
    ) -> TaskPlan:
        """A plan for *goal*; *spots* pin where push targets stood (x, y in m) when the goal
        was first planned (a re-plan keeps them)."""
        return plan_from_goal(goal, environment, markers, PlanHints(spots=dict(spots)) if spots else None)

    def revise(
        self, feedback: str, plan: TaskPlan | None, environment: Environment, markers: MarkerMap | None = None
    ) -> TaskPlan:
        """The plan changed by the user's *feedback* on *plan* (the previous one):
        corrections change its goal (:func:`leracs.planning.symbolic.goal_edits.revise_goal`),
        reported failures become hints, and the same steps are not proposed again when
        another way exists. Without a previous plan, or one made for no goal (its
        ``intent`` is None), the feedback is a new instruction."""
        if plan is None or plan.intent is None:
            return self.plan(feedback, environment, markers)
        before = plan.intent
        revision = goal_edits.revise_goal(
            feedback, before.goal, environment, markers, before.instruction, plan.question
        )
        steps = tuple(plan.task_cohesion.task_sequence)
        intent = Intent(
            goal=revision.goal,
            instruction=revision.instruction or before.instruction,
            pick_after=_joined(before.pick_after, revision.pick_after),
            place_after=_joined(before.place_after, revision.place_after),
            avoid=before.avoid | ({steps} if steps and not revision.agreed else set()),
        )
        understanding = revision.understanding
        if not understanding.questions and revision.changes:
            understanding.notes = [*understanding.notes, "changed: " + "; ".join(revision.changes)]
        hints = PlanHints(dict(intent.pick_after), dict(intent.place_after), intent.avoid)
        return plan_understanding(understanding, environment, markers, intent.instruction, hints, intent)

    def read_turn(self, state: DialogueState, text: str, context: TurnContext) -> Reading:
        """What the user's turn *text* does to the conversation in *state* (:mod:`.turns`)."""
        from leracs.planning.symbolic import turns  # imports the dialogue contract, which imports the Goal from here

        return turns.read_turn(state, text, context)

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


__all__ = [
    "OfflinePlanError",
    "SymbolicPlanner",
    "UnseenMarkerError",
    "groundings",
    "plan_calls",
    "plan_from_goal",
    "plan_grounded",
    "symbolic_planner",
]

"""The persona driver: one persona reaches one scenario's goal through a real chat session.

:func:`run_trial` takes a fresh :class:`~leracs.session.chat.ChatSession` and a
:class:`~leracs.experiments.personas.agent.PersonaAgent` and goes through the turns a
person goes through (thesis App. 6.2.2): the acceptance scale before; a snapshot, whose
environment the persona approves or corrects (at most :data:`MAX_ROUNDS` feedback
messages); the persona's own instruction for the goal; the plan, which the persona
approves, corrects or replaces by a new instruction (at most :data:`MAX_ROUNDS` in all);
optionally the execution; the acceptance scale after. Everything the session does is
written to its store as it happens; the persona's ratings and the driver's remarks are
added as system notes, so the store holds the whole conversation turn by turn.

What is measured (thesis Sec. 2.2.2):

* **environment conversion** — the approved environment agrees with the table;
* **task conversion** — an approved plan reaches the scenario's goal (judged with the
  scenario's goal predicate on the checker's predicted environment and the nominal marker
  positions after the plan, objects named as they really are on the table);
* **errors** — a plan approved that misses the goal; feedback that breaks a correct
  result (a correct environment made wrong, or a plan that reached the goal replaced by
  one that does not); an instruction that contradicts the goal (its plan passes the
  check but does not reach the goal); an environment approved that differs from the table;
* **rounds** — feedback messages per review; tries = 1 + environment rounds + task
  rounds, as in the thesis's data; plan tries = plans shown (1 + task rounds, as the
  validation experiment counts them);
* **feedback kinds** — what each of the persona's turns on a plan was, in order, in the
  classification of :mod:`leracs.experiments.human_feedback` that the validation
  experiment records (approve, answer, destination, object, reverse, add, remove,
  restate), with ``other`` for words the persona does not classify (a remark, a chat
  model's own words) and ``restate`` for a new instruction that does not say its kind.
"""

from __future__ import annotations

import random
import time
from dataclasses import dataclass, field

from leracs.errors import LeracsError, UsageError
from leracs.experiments.human_feedback import Outcome
from leracs.experiments.personas.acceptance import AcceptanceRatings, format_ratings
from leracs.experiments.personas.agent import (
    EnvironmentView,
    Experience,
    InstructionView,
    PersonaAgent,
    PlanView,
    Reply,
    TrialBrief,
)
from leracs.experiments.rephrase import rephrase
from leracs.experiments.scenarios import Scenario, Verdict, WorldOutcome, positions_of, predicted_outcome
from leracs.experiments.simulated_user import environments_agree, state_sentence
from leracs.planning.plan import TaskPlan
from leracs.robot.markers import MarkerMap
from leracs.scene.entities import Entity, State
from leracs.scene.environment import Environment
from leracs.session.chat import MAX_TEXT_CHARS, PROMPT_ENVIRONMENT, PROMPT_INSTRUCTION, ChatSession
from leracs.session.components import CheckReport
from leracs.session.events import Role, Turn, TurnKind
from leracs.session.machine import MAX_FEEDBACK_ROUNDS

#: Feedback messages a persona may give per review (thesis: four chances).
MAX_ROUNDS = MAX_FEEDBACK_ROUNDS
#: The kind of plan feedback whose words the persona does not classify.
UNCLASSIFIED = "other"


def feedback_kind(reply: Reply) -> str:
    """The kind of *reply* to a plan: approve, the kind the persona gave, ``restate`` for a
    new instruction, :data:`UNCLASSIFIED` for other words."""
    if reply.action == "approve" or (reply.action == "feedback" and not reply.text.strip()):
        return "approve"
    if reply.kind is not None:
        return reply.kind
    return "restate" if reply.action == "instruction" else UNCLASSIFIED


@dataclass
class ErrorCounts:
    """Errors a persona made in one scenario (see the module doc)."""

    plan_misses_goal: int = 0
    feedback_breaks: int = 0
    instruction_contradicts: int = 0
    environment_approved_wrong: int = 0

    @property
    def total(self) -> int:
        return (
            self.plan_misses_goal
            + self.feedback_breaks
            + self.instruction_contradicts
            + self.environment_approved_wrong
        )


@dataclass
class TrialRecord:
    """What happened when one persona went through one scenario."""

    persona_id: str
    persona_name: str
    category: str
    persona_kind: str
    brief: TrialBrief
    session_id: str
    instructions: list[str] = field(default_factory=list)
    environment_ok: bool = False
    task_ok: bool = False
    plan_approved: bool = False
    environment_rounds: int = 0
    task_rounds: int = 0
    #: the kind of each of the persona's turns on a plan, in order (see :func:`feedback_kind`)
    feedback_kinds: list[str] = field(default_factory=list)
    errors: ErrorCounts = field(default_factory=ErrorCounts)
    before: AcceptanceRatings | None = None
    after: AcceptanceRatings | None = None
    verdict: str = ""
    executed: bool | None = None
    executed_goal: bool | None = None
    duration_s: float = 0.0

    @property
    def tries(self) -> int:
        return 1 + self.environment_rounds + self.task_rounds

    @property
    def plan_tries(self) -> int:
        """Plans shown until the approved one (all of them when none was approved)."""
        return 1 + self.task_rounds


# ---- what a person at the table knows ----------------------------------------------------------
def describe_table(truth: Environment) -> str:
    """The table in words: one sentence per object (``the red cube (marker 3) is on the table``)."""
    sentences = [state_sentence(o, truth.object_states[str(o)]) for o in truth.objects if str(o) in truth.object_states]
    return "; ".join(sentences) + "." if sentences else "nothing."


def named_as_on_table(environment: Environment, truth: Environment) -> Environment:
    """*environment* with every object renamed to what its marker really is on the table."""
    rename: dict[Entity, Entity] = {}
    for obj in environment.objects:
        real = truth.by_marker(obj.marker_id) if obj.marker_id is not None else None
        if real is not None and real != obj:
            rename[obj] = real
    if not rename:
        return environment
    objects = list(dict.fromkeys(rename.get(o, o) for o in environment.objects))
    states: dict[str, State] = {}
    for obj in environment.objects:
        state = environment.object_states.get(str(obj))
        if state is None:
            continue
        target = rename.get(state.target, state.target) if state.target is not None else None
        states.setdefault(str(rename.get(obj, obj)), State(kind=state.kind, target=target))
    return Environment(
        assets=list(environment.assets),
        asset_states=dict(environment.asset_states),
        objects=objects,
        object_states=states,
    )


def approvable(plan: TaskPlan | None, report: CheckReport | None) -> bool:
    """Whether the session would accept approving *plan*: it has steps and passes the check."""
    return plan is not None and report is not None and bool(plan.task_cohesion.task_sequence) and report.summary.ok


def judge_plan(
    scenario: Scenario,
    plan: TaskPlan | None,
    report: CheckReport | None,
    markers: MarkerMap,
    truth: Environment | None,
) -> Verdict | None:
    """Whether *plan* would reach the scenario's goal (None when it cannot be run)."""
    if plan is None or report is None or not approvable(plan, report):
        return None
    try:
        outcome = predicted_outcome(plan, markers)
    except LeracsError as exc:
        return Verdict(ok=False, reason=f"the plan cannot be followed: {exc}")
    environment = report.predicted if report.predicted is not None else plan.environment_after
    if truth is not None:
        environment = named_as_on_table(environment, truth)
    return scenario.goal.check(outcome.model_copy(update={"environment": environment}))


def plan_outcome(
    plan: TaskPlan | None, report: CheckReport | None, markers: MarkerMap, truth: Environment | None
) -> Outcome | None:
    """Where *plan* leaves the objects (in the table's names) and what it hands over; None
    when it cannot be run."""
    if plan is None or report is None or not approvable(plan, report):
        return None
    try:
        handed = predicted_outcome(plan, markers).handed
    except LeracsError:
        return None
    environment = report.predicted if report.predicted is not None else plan.environment_after
    if truth is not None:
        environment = named_as_on_table(environment, truth)
    return Outcome(environment, handed)


def _robot_text(turns: list[Turn], *skip: str) -> str:
    """What the robot said in *turns* (texts, errors, questions), without the standard prompts."""
    lines = [
        t.text
        for t in turns
        if t.role is Role.ROBOT and t.kind in (TurnKind.TEXT, TurnKind.ERROR, TurnKind.QUESTION) and t.text not in skip
    ]
    return "\n".join(line for line in lines if line)


def _plan_text(turns: list[Turn]) -> str:
    """The robot's answer as the chat shows it: the plan, its check, a question, an error."""
    shown = [
        t.text
        for t in turns
        if t.role is Role.ROBOT and t.kind in (TurnKind.PLAN, TurnKind.QUESTION, TurnKind.TEXT, TurnKind.ERROR)
    ]
    return "\n".join(shown)


def _refusal(plan: TaskPlan | None) -> str:
    """Why approving now is refused (the plan is not approvable)."""
    why = (
        "the planner asks a question instead of giving steps"
        if plan is not None and not plan.task_cohesion.task_sequence
        else "there is no plan that passes the check"
    )
    return f"This plan cannot be approved: {why}; give feedback or a new instruction."


def _error_text(turns: list[Turn]) -> str:
    return "\n".join(t.text for t in turns if t.kind is TurnKind.ERROR)


# ---- one trial --------------------------------------------------------------------------------
class _Trial:
    def __init__(
        self,
        session: ChatSession,
        agent: PersonaAgent,
        scenario: Scenario,
        brief: TrialBrief,
        execute: bool,
    ) -> None:
        self.session = session
        self.agent = agent
        self.scenario = scenario
        self.brief = brief
        self.execute = execute
        persona = agent.persona
        self.record = TrialRecord(
            persona_id=persona.id,
            persona_name=persona.name,
            category=persona.category.value,
            persona_kind=agent.kind,
            brief=brief,
            session_id=session.id,
        )
        self.truth: Environment | None = None

    # ---- helpers ------------------------------------------------------------------------------
    def _ground_truth(self) -> Environment | None:
        host = self.session.components.host
        return host.call(host.rig.ground_truth)

    def _note(self, text: str) -> None:
        self.session.note(text)

    @staticmethod
    def _fit(text: str) -> str:
        return text.strip()[:MAX_TEXT_CHARS]

    # ---- the stages ---------------------------------------------------------------------------
    def run(self) -> TrialRecord:
        started = time.perf_counter()
        persona = self.agent.persona
        self.agent.begin(self.brief)
        self._note(
            f"Persona {persona.id} {persona.name} ({persona.category.label}, {self.agent.kind}) starts "
            f"{self.brief.setting} scenario {self.brief.scenario}: {self.brief.goal_instruction}"
        )
        self.record.before = self.agent.rate("before")
        self._note("Persona ratings before (van der Laan):\n" + format_ratings(self.record.before))
        self._environment()
        self._task()
        experience = Experience(
            environment_ok=self.record.environment_ok,
            task_ok=self.record.task_ok,
            environment_rounds=self.record.environment_rounds,
            task_rounds=self.record.task_rounds,
            outcome_text=self._outcome_text(),
        )
        self.record.after = self.agent.rate("after", experience)
        self._note("Persona ratings after (van der Laan):\n" + format_ratings(self.record.after))
        self.record.duration_s = round(time.perf_counter() - started, 3)
        return self.record

    def _environment(self) -> None:
        session, record = self.session, self.record
        turns = session.snapshot()
        self.truth = self._ground_truth()
        table = describe_table(self.truth) if self.truth is not None else ""
        reply = ""
        while True:
            assert session.environment is not None
            view = EnvironmentView(
                text=session.environment.dumps(),
                environment=session.environment,
                truth=self.truth,
                table_text=table,
                reply=reply,
                round=record.environment_rounds,
                rounds_left=MAX_ROUNDS - record.environment_rounds,
            )
            answer = self.agent.review_environment(view)
            text = self._fit(answer.text)
            if answer.action == "approve" or not text:
                break
            if record.environment_rounds >= MAX_ROUNDS:
                self._note("No feedback rounds left for the environment; the persona goes on with it.")
                break
            was_right = self._environment_right()
            record.environment_rounds += 1
            turns = session.feedback(text)
            if was_right and not self._environment_right():
                record.errors.feedback_breaks += 1
            reply = _robot_text(turns, PROMPT_ENVIRONMENT)
        session.approve()
        record.environment_ok = self._environment_right()
        if not record.environment_ok:
            record.errors.environment_approved_wrong += 1

    def _environment_right(self) -> bool:
        environment = self.session.environment
        return environment is not None and self.truth is not None and environments_agree(environment, self.truth)

    def _verdict(self) -> Verdict | None:
        session = self.session
        return judge_plan(self.scenario, session.plan, session.check_report, session.markers, self.truth)

    def _task(self) -> None:
        session, record = self.session, self.record
        assert session.environment is not None
        table = describe_table(self.truth) if self.truth is not None else ""
        view = InstructionView(
            brief=self.brief,
            environment=session.environment,
            environment_text=session.environment.dumps(),
            truth=self.truth,
            table_text=table,
            prompt=PROMPT_INSTRUCTION,
        )
        instruction = self._fit(self.agent.write_instruction(view))
        record.instructions.append(instruction)
        turns = session.instruction(instruction)
        verdict = self._verdict()
        self._count_contradiction(verdict)
        shown = _plan_text(turns)
        while True:
            plan = session.plan
            view_plan = PlanView(
                text=shown,
                plan=plan,
                approvable=approvable(plan, session.check_report),
                question=plan.question if plan is not None else "",
                error=_error_text(turns),
                verdict=verdict,
                instruction=record.instructions[-1],
                environment=session.environment,
                round=record.task_rounds,
                rounds_left=MAX_ROUNDS - record.task_rounds,
                goal=self.scenario.goal,
                truth=self.truth,
                outcome=plan_outcome(session.plan, session.check_report, session.markers, self.truth),
            )
            answer = self.agent.review_plan(view_plan)
            text = self._fit(answer.text)
            if view_plan.question and answer.action != "approve" and (not text or text in record.instructions):
                # a person asked a question answers it or says the goal another way, never the same words
                rng = random.Random(f"{self.brief.scenario}:{record.task_rounds}")
                text = rephrase(self.brief.goal_instruction, view_plan.question, record.instructions,
                                session.environment, rng, goal=self.scenario.goal)
                answer = Reply("instruction", text)
            kind = feedback_kind(Reply(answer.action, text, answer.kind))
            if kind == "approve":
                record.feedback_kinds.append(kind)
                if view_plan.approvable:
                    session.approve()
                    record.plan_approved = True
                    break
                refusal = _refusal(plan)
                self._note(refusal)
                if record.task_rounds >= MAX_ROUNDS:
                    break
                record.task_rounds += 1
                shown = refusal + "\n" + shown
                continue
            if record.task_rounds >= MAX_ROUNDS:
                self._note("No feedback rounds left for the plan; no plan was approved.")
                break
            reached = verdict is not None and verdict.ok
            record.task_rounds += 1
            record.feedback_kinds.append(kind)
            if answer.action == "instruction" and text:
                record.instructions.append(text)
                turns = session.instruction(text)
                verdict = self._verdict()
                self._count_contradiction(verdict)
            else:
                turns = session.feedback(text)
                verdict = self._verdict()
            if reached and not (verdict is not None and verdict.ok):
                record.errors.feedback_breaks += 1
            shown = _plan_text(turns)
        record.task_ok = record.plan_approved and verdict is not None and verdict.ok
        record.verdict = verdict.reason if verdict is not None else "no plan that can be run"
        if record.plan_approved and not record.task_ok:
            record.errors.plan_misses_goal += 1
        if record.plan_approved and self.execute:
            self._execute()

    def _count_contradiction(self, verdict: Verdict | None) -> None:
        if verdict is not None and not verdict.ok:
            self.record.errors.instruction_contradicts += 1

    def _execute(self) -> None:
        session = self.session
        host = session.components.host
        start_markers = host.call(host.rig.ground_truth_markers) or {}
        outcome = session.execute()
        self.record.executed = outcome.executed
        world = host.rig.world
        if world is not None:  # the simulated rig: judge the world itself
            from leracs.experiments.validation import world_outcome

            observed_world = host.call(lambda: world_outcome(world, positions_of(start_markers)))
            self.record.executed_goal = self.scenario.goal.check(observed_world).ok
            return
        truth_after = self._ground_truth()
        after_markers = host.call(host.rig.ground_truth_markers) or {}
        if truth_after is None:
            return
        plan = session.plan
        handed = None
        held = truth_after.held()
        if plan is not None and plan.task_cohesion.task_sequence and held is not None:
            last = plan.task_cohesion.task_sequence[-1]
            handed = held.marker_id if last.startswith("hand_over") else None
        observed = WorldOutcome(
            environment=truth_after,
            positions_m=positions_of(after_markers),
            initial_positions_m=positions_of(start_markers),
            handed=handed,
        )
        self.record.executed_goal = self.scenario.goal.check(observed).ok

    def _outcome_text(self) -> str:
        record = self.record
        if not record.plan_approved:
            return "The session ended without an approved plan."
        if record.executed is None:
            return "Task plan approved and saved; the session is complete."
        if record.executed_goal:
            return "The robot executed the plan and the task was completed successfully."
        return "The robot executed the plan, but the task was not completed."


def run_trial(
    session: ChatSession,
    agent: PersonaAgent,
    scenario: Scenario,
    *,
    seed: int = 0,
    execute: bool = False,
) -> TrialRecord:
    """Let *agent* reach *scenario*'s goal through *session* (new, never snapshotted)."""
    if session.machine.state.value != "new":
        raise UsageError(f"the persona needs a new session; session {session.id} is {session.machine.state.value}")
    brief = TrialBrief(
        setting=scenario.setting,
        scenario=scenario.number,
        goal_instruction=scenario.goal_instruction,
        task_type=scenario.task_type,
        seed=seed,
    )
    return _Trial(session, agent, scenario, brief, execute).run()

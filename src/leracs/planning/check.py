"""The plan checker: symbolic execution of a TaskPlan before anything moves.

:func:`check_plan` reads every step of the task sequence with the primitive registry,
runs the steps on the symbolic state (:func:`leracs.robot.dryrun.dry_run`: each
primitive's preconditions and effects), and adds the plan-level rules of the thesis's
query prompt: the plan starts with ``all_update()``, ``init_constraints()``; one step
instruction per action; only known primitives and marker ids; every object of
``environment_before`` is tracked in ``environment_after``.

The checker's own prediction of the environment after the plan is what the session uses.
Where the model's ``environment_after`` says something else, the difference is shown but
does not by itself reject the plan (the thesis's examples write ``on_something(<case>)``
for a block inside a case, which counts as the same here).
"""

from __future__ import annotations

import re
from collections.abc import Iterable
from dataclasses import dataclass, field
from enum import StrEnum

from leracs.errors import LeracsError
from leracs.planning.plan import TaskPlan
from leracs.robot.calls import Call, CallSyntaxError, read_call
from leracs.robot.dryrun import dry_run
from leracs.robot.primitives import REGISTRY
from leracs.robot.registry import ArgType, PrimitiveRegistry
from leracs.scene.entities import State, StateKind
from leracs.scene.environment import Environment

#: The steps every plan starts with, in this order (thesis query rule 1).
SETUP_STEPS = ("all_update", "init_constraints")


class PlanCheckError(LeracsError):
    """A plan that failed the check was about to be used; the message lists why."""


class IssueKind(StrEnum):
    """What kind of rule a plan breaks."""

    EMPTY = "empty_plan"
    SETUP = "setup_steps"
    STEP_INSTRUCTIONS = "step_instructions"
    SYNTAX = "bad_step"
    UNKNOWN_PRIMITIVE = "unknown_primitive"
    BAD_ARGUMENT = "bad_argument"
    UNKNOWN_MARKER = "unknown_marker"
    PRECONDITION = "precondition"
    LOST_OBJECT = "lost_object"


@dataclass(frozen=True)
class CheckIssue:
    """One broken rule; ``step`` is the 1-based position in the task sequence, if any."""

    kind: IssueKind
    message: str
    step: int | None = None
    call: str = ""

    def __str__(self) -> str:
        if self.step is None:
            return self.message
        return f"step {self.step} {self.call}: {self.message}"


@dataclass(frozen=True)
class CheckResult:
    """The verdict on a plan: issues (any one rejects it) and the predicted environment.

    ``differences`` compare the model's ``environment_after`` with ``predicted_after``;
    ``before_differences`` compare the model's ``environment_before`` with the
    environment the plan was checked against. Neither rejects the plan.
    """

    issues: tuple[CheckIssue, ...]
    calls: tuple[Call, ...]
    predicted_after: Environment
    differences: tuple[str, ...] = ()
    before_differences: tuple[str, ...] = ()
    kinds: frozenset[IssueKind] = field(default_factory=frozenset)

    @property
    def ok(self) -> bool:
        return not self.issues

    def problem_text(self) -> str:
        """The issues as text for the model to repair the plan (empty when ok)."""
        if self.ok:
            return ""
        lines = [f"the plan fails the check ({_count(len(self.issues), 'problem')}):"]
        lines += [f"- {issue}" for issue in self.issues]
        return "\n".join(lines)

    def report(self) -> str:
        """A human-readable verdict: passed or the issues, then the differences."""
        verdict = "passed" if self.ok else f"FAILED ({_count(len(self.issues), 'problem')})"
        lines = [f"check: {verdict}"]
        lines += [f"  - {issue}" for issue in self.issues]
        if self.before_differences:
            lines.append("environment_before differs from the environment the plan was checked against:")
            lines += [f"  - {d}" for d in self.before_differences]
        if self.differences:
            lines.append("environment_after differs from the checker's prediction (the prediction is used):")
            lines += [f"  - {d}" for d in self.differences]
        return "\n".join(lines)

    def checked_plan(self, plan: TaskPlan) -> TaskPlan:
        """*plan* with the checker's predicted environment_after; raises if the check failed."""
        if not self.ok:
            raise PlanCheckError(self.problem_text())
        return plan.model_copy(update={"environment_after": self.predicted_after})


def check_plan(
    plan: TaskPlan,
    environment: Environment,
    registry: PrimitiveRegistry = REGISTRY,
    markers: Iterable[str] | None = None,
) -> CheckResult:
    """Check *plan* against *environment* (the scene it will run in).

    *markers* are the marker ids the robot can address (its marker map, e.g. the keys of
    a :data:`~leracs.robot.markers.MarkerMap`); None skips that check.
    """
    known_markers = None if markers is None else frozenset(str(m) for m in markers)
    cohesion = plan.task_cohesion
    steps = cohesion.task_sequence
    issues: list[CheckIssue] = []
    if not steps:
        asked = f"; the model asks: {plan.question.strip()}" if plan.question.strip() else ""
        issues.append(CheckIssue(IssueKind.EMPTY, f"the plan has no steps{asked}"))
    if len(cohesion.step_instructions) != len(steps):
        issues.append(
            CheckIssue(
                IssueKind.STEP_INSTRUCTIONS,
                f"{len(steps)} actions but {len(cohesion.step_instructions)} step instructions; give one per action",
            )
        )

    calls: list[Call] = []
    positions: list[int] = []  # 1-based plan step of each parsed call
    flagged: set[int] = set()  # plan steps already reported for an unknown marker
    listed = {o.marker_id for o in environment.objects if o.marker_id is not None}
    for index, step in enumerate(steps, start=1):
        call = _read_step(step, index, registry, issues)
        if call is None:
            continue
        calls.append(call)
        positions.append(index)
        for issue in _marker_issues(call, index, environment, listed, registry, known_markers):
            issues.append(issue)
            flagged.add(index)

    names = [_name_of(step) for step in steps[: len(SETUP_STEPS)]]
    if steps and tuple(names) != SETUP_STEPS:
        wanted = ", ".join(f"{n}()" for n in SETUP_STEPS)
        got = ", ".join(steps[: len(SETUP_STEPS)])
        issues.append(CheckIssue(IssueKind.SETUP, f"a plan must start with {wanted}; this one starts with {got}"))

    run = dry_run(calls, environment, registry)
    for dry in run.issues:
        position = positions[dry.step - 1]
        if position not in flagged:
            issues.append(CheckIssue(IssueKind.PRECONDITION, dry.message, position, dry.call))
    predicted = run.environment_after or environment

    tracked_after = {str(o) for o in plan.environment_after.objects}
    stated_after = plan.environment_after.object_states
    must_track = dict.fromkeys(str(o) for o in [*environment.objects, *plan.environment_before.objects])
    for name in must_track:
        if name not in tracked_after or name not in stated_after:
            where = "objects" if name not in tracked_after else "object_states"
            issues.append(
                CheckIssue(
                    IssueKind.LOST_OBJECT,
                    f"environment_after lost track of {name} (not in its {where}); "
                    "every object of environment_before must be listed, with its state",
                )
            )

    issues.sort(key=lambda i: (i.step is not None, i.step or 0))
    return CheckResult(
        issues=tuple(issues),
        calls=tuple(calls),
        predicted_after=predicted,
        differences=tuple(_differences(predicted, plan.environment_after, "the plan says", "the checker predicts")),
        before_differences=tuple(
            _differences(environment, plan.environment_before, "environment_before says", "the scene has")
        ),
        kinds=frozenset(i.kind for i in issues),
    )


def _count(n: int, noun: str) -> str:
    return f"{n} {noun}{'s' if n != 1 else ''}"


#: The name of a step as :func:`leracs.robot.calls.read_call` reads it (``self.`` allowed).
_STEP_NAME = re.compile(r"\s*(?:self\s*\.\s*)?([A-Za-z_][A-Za-z0-9_]*)\s*\(")


def _name_of(step: str) -> str:
    match = _STEP_NAME.match(step)
    return match.group(1) if match else ""


def _read_step(step: str, index: int, registry: PrimitiveRegistry, issues: list[CheckIssue]) -> Call | None:
    name = _name_of(step)
    if not name:
        try:
            read_call(step)
        except LeracsError as exc:
            issues.append(CheckIssue(IssueKind.SYNTAX, str(exc), index, step))
            return None
    if name not in registry:
        known = ", ".join(f"{n}()" for n in registry.names())
        issues.append(
            CheckIssue(
                IssueKind.UNKNOWN_PRIMITIVE,
                f"unknown primitive {name}(); the known ones are {known}",
                index,
                step,
            )
        )
        return None
    try:
        return registry.parse(step)
    except CallSyntaxError as exc:
        issues.append(CheckIssue(IssueKind.SYNTAX, str(exc), index, step))
    except LeracsError as exc:
        issues.append(CheckIssue(IssueKind.BAD_ARGUMENT, str(exc), index, step))
    return None


def _marker_issues(
    call: Call,
    index: int,
    environment: Environment,
    listed: set[str],
    registry: PrimitiveRegistry,
    known_markers: frozenset[str] | None,
) -> list[CheckIssue]:
    out: list[CheckIssue] = []
    for spec, value in zip(registry.get(call.name).args, call.args, strict=True):
        if spec.type is not ArgType.MARKER_ID or not isinstance(value, str):
            continue
        if value not in listed:
            ids = ", ".join(f'"{m}"' for m in environment.marker_ids()) or "none"
            out.append(
                CheckIssue(
                    IssueKind.UNKNOWN_MARKER,
                    f'unknown marker "{value}"; the environment has markers {ids}',
                    index,
                    str(call),
                )
            )
        elif known_markers is not None and value not in known_markers:
            detected = ", ".join(f'"{m}"' for m in sorted(known_markers, key=_marker_order)) or "none"
            out.append(
                CheckIssue(
                    IssueKind.UNKNOWN_MARKER,
                    f'marker "{value}" is not in the robot\'s marker map (detected: {detected}); '
                    "run all_update() with the marker in view",
                    index,
                    str(call),
                )
            )
    return out


def _marker_order(marker_id: str) -> tuple[int, str]:
    return (int(marker_id), "") if marker_id.isdigit() else (1 << 30, marker_id)


def _same_state(a: State | None, b: State | None) -> bool:
    """Equal states, counting on_something(<x_case>) as inside_something(<x_case>)."""
    if a == b:
        return True
    if a is None or b is None or a.target != b.target or a.target is None:
        return False
    placed = {StateKind.ON_SOMETHING, StateKind.INSIDE_SOMETHING}
    return a.kind in placed and b.kind in placed and a.target.kind.endswith("case")


def _differences(reference: Environment, model: Environment, says: str, holds: str) -> list[str]:
    """Where *model* (what the model wrote) differs from *reference* (what holds)."""
    out: list[str] = []
    mine = {str(o) for o in reference.objects}
    for obj in model.objects:
        if str(obj) not in mine:
            out.append(f"{obj} is not in the environment")
    for obj in reference.objects:
        name = str(obj)
        theirs = model.object_states.get(name)
        if theirs is None:
            continue  # a missing object is a lost-track issue, reported once
        ours = reference.object_states.get(name)
        if not _same_state(ours, theirs):
            out.append(f"{name}: {says} {theirs}, {holds} {ours}")
    return out

"""Dialogues through the chat session: does the conversation end with the goal the user meant?

Every line of the dialogue corpus (:mod:`leracs.planning.corpus.dialogues`) is played
through a :class:`~leracs.session.chat.ChatSession` with the ``symbolic`` planner, on its
setting's table (layout seed 0, the ground-truth environment): snapshot, approve the
environment, the first turn as the instruction, each later turn as the terminal sends it
(feedback while a plan or question is under review; an empty turn presses Enter). When a
turn approves the plan, the plan "runs" in the symbolic model (the registry's dry run for
the states, the push geometry for the positions), the session takes a new snapshot of the
table as it is then, and the next turn is the next instruction.

A dialogue is right when, after its last turn, the plan under discussion reaches the
expected goal (:func:`leracs.planning.corpus.judge.judge`: the same goal read, or the plan
reaches it in the symbolic model), and, when the last turn approves, the session approved
it; a dialogue that expects a question is right when the session holds no plan to run.
Prints per split ``dialogue_accuracy_<split>``, ``turns_to_goal_<split>`` (mean user turns
until the plan first reaches the goal, over the right dialogues), ``wrong_goal_rate_<split>``
(the share that end approving a plan that does not reach the expected goal), the accuracy
per kind, and ``plan_ms`` (mean and 95th percentile, per user turn, of the time spent in
the planner: reading the turn and planning; the store's writes are not counted). The
failures of ``dev`` only are listed: nobody tunes on the held-out splits.

    .venv/bin/python bench/dialogue.py [--splits dev,test,fresh] [--quiet]
"""

from __future__ import annotations

import argparse
import collections
import statistics
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

from leracs.errors import LeracsError
from leracs.experiments.table_rig import TableRig, table_service
from leracs.planning.corpus.dialogues import DIALOGUE_SPLITS, DialogueLine, load_dialogues
from leracs.planning.corpus.judge import Outcome as PlanOutcome
from leracs.planning.corpus.judge import judge, scene_of
from leracs.planning.registry import make_planner
from leracs.robot.markers import MarkerMap
from leracs.session.chat import ChatSession
from leracs.session.events import Role, TurnKind
from leracs.session.machine import State
from leracs.session.service import SessionService


class TimedPlanner:
    """The planner, with the time spent in its calls (reading a turn and planning) added up."""

    def __init__(self, planner: Any) -> None:
        self.planner = planner
        self.spent_s = 0.0

    def _timed(self, name: str, *args: Any) -> Any:
        started = time.perf_counter()
        try:
            return getattr(self.planner, name)(*args)
        finally:
            self.spent_s += time.perf_counter() - started

    def plan(self, *args: Any) -> Any:
        return self._timed("plan", *args)

    def plan_goal(self, *args: Any) -> Any:
        return self._timed("plan_goal", *args)

    def revise(self, *args: Any) -> Any:
        return self._timed("revise", *args)

    def read_turn(self, *args: Any) -> Any:
        return self._timed("read_turn", *args)


class Played:
    """What one dialogue did."""

    def __init__(self) -> None:
        self.right = False
        self.wrong_goal = False
        self.turns_to_goal: int | None = None
        self.turn_ms: list[float] = []
        self.replies: list[str] = []


def _holds(line: DialogueLine, session: ChatSession, markers: MarkerMap, ran: int | None, kept: bool = False) -> bool:
    """Whether the dialogue is where *line* expects it after a turn. *kept*: the turn kept the
    plan shown before it under review, unapproved (feedback that cannot be read keeps the plan
    and asks, as the conversation's contract says), which is asking too."""
    plan = None if session.plan_id is not None and session.plan_id == ran else session.plan
    if line.expects_question:
        return plan is None or not plan.task_cohesion.task_sequence or kept
    if plan is None:
        return False
    produced = getattr(getattr(session, "dialogue", None), "goal", None)
    return judge(line.goal, produced, plan, markers)


def play(line: DialogueLine, service: SessionService, rig: TableRig, planner: TimedPlanner) -> Played:
    out = Played()
    ran: int | None = None  # the plan that ran: no longer under discussion
    session = service.create_session()
    session.snapshot()
    session.approve()
    kept = False
    for number, text in enumerate(line.turns, 1):
        seen = len(service.store.turns(session.id))
        spent_s = planner.spent_s
        shown = session.plan_id if session.machine.state is State.PLAN_REVIEW else None
        try:
            state = session.machine.state
            if state is State.PLAN_APPROVED:
                assert session.plan is not None
                after = PlanOutcome(session.plan, rig.markers)
                rig.ran(session.plan.environment_after, after.end)
                ran = session.plan_id
                session.snapshot()
                session.approve()
                state = session.machine.state
            if state is State.AWAITING_INSTRUCTION:
                if text.strip():
                    session.instruction(text)
            elif text.strip():
                session.feedback(text)
            else:
                session.approve()
        except LeracsError as exc:
            out.replies.append(f"(!) {exc}")
        out.turn_ms.append((planner.spent_s - spent_s) * 1000.0)
        kept = shown is not None and session.plan_id == shown and session.machine.state is State.PLAN_REVIEW
        for turn in service.store.turns(session.id)[seen:]:
            if turn.role is Role.ROBOT and turn.kind in (TurnKind.TEXT, TurnKind.ERROR):
                out.replies.append(turn.text)
        if out.turns_to_goal is None and _holds(line, session, rig.markers, ran, kept):
            out.turns_to_goal = number
    right = _holds(line, session, rig.markers, ran, kept)
    approved = session.machine.state is State.PLAN_APPROVED
    if line.kind == "approval" and not approved:
        right = False
    out.right = right
    out.wrong_goal = approved and not right
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--splits", default=",".join(DIALOGUE_SPLITS), help="splits to play (comma-separated)")
    parser.add_argument("--quiet", action="store_true", help="do not list the failures of dev")
    args = parser.parse_args()
    splits = [s.strip() for s in args.splits.split(",") if s.strip()]
    symbolic = make_planner("symbolic")
    warm = getattr(symbolic, "warm_up", None)
    if callable(warm):
        warm()
    planner = TimedPlanner(symbolic)
    all_ms: list[float] = []
    with tempfile.TemporaryDirectory() as folder:
        for split in splits:
            lines = load_dialogues(split)
            if not lines:
                print(f"dialogue_accuracy_{split}: n/a (no dialogues)")
                continue
            results = []
            by_kind: dict[str, list[int]] = collections.defaultdict(lambda: [0, 0])
            for line in lines:
                env, markers = scene_of(line.setting)
                rig = TableRig(env, markers)
                service = table_service(Path(folder) / split / line.id, line.setting, planner, rig)  # type: ignore[arg-type]
                played = play(line, service, rig, planner)
                service.close()
                results.append((line, played))
                by_kind[line.kind][0] += played.right
                by_kind[line.kind][1] += 1
                all_ms += played.turn_ms
            right = [p for _, p in results if p.right]
            reached = [p.turns_to_goal for p in right if p.turns_to_goal is not None]
            print(f"dialogue_accuracy_{split}: {len(right) / len(results):.3f} ({len(right)}/{len(results)})")
            print(f"turns_to_goal_{split}: {statistics.fmean(reached) if reached else float('nan'):.2f}")
            wrong = sum(p.wrong_goal for _, p in results)
            print(f"wrong_goal_rate_{split}: {wrong / len(results):.3f} ({wrong}/{len(results)})")
            for kind, (good, total) in sorted(by_kind.items()):
                print(f"  kind {kind}: {good}/{total}")
            if split == "dev" and not args.quiet:
                for line, played in results:
                    if played.right:
                        continue
                    print(f"FAIL dev {line.id} [{line.setting}/{line.style}/{line.kind}] {line.turns!r}")
                    print(f"     expected {[lit.model_dump() for lit in line.goal.literals] or 'a question'}")
                    print(f"     robot said {played.replies[-3:]!r}")
    if all_ms:
        print(f"plan_ms: {statistics.fmean(all_ms):.1f}")
        print(f"plan_ms_p95: {float(np.percentile(all_ms, 95)):.1f}")


if __name__ == "__main__":
    main()

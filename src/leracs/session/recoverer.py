"""Recovering in a chat session: the world disagreed with the plan, so look and plan again.

The :class:`Recoverer` tells the user what disagreed, records the new look, keeps the
goal of the plan (where its planner plans goals; :func:`leracs.session.replan.goal_to_keep`)
with the spots its push targets stood on, plans toward it from what is seen now
(:func:`leracs.session.recovery.plan_again`) and stores the new plan, or says why the goal
is out of reach.
"""

from __future__ import annotations

import time

from leracs.planning.plan import TaskPlan
from leracs.robot.base import Workspace
from leracs.robot.markers import MarkerMap
from leracs.session import recovery as rec
from leracs.session import replan
from leracs.session.components import Observation
from leracs.session.events import Role, TurnKind
from leracs.session.parts import RunParts


class Recoverer(RunParts):
    """Plans a session again after a mismatch, toward the same goal."""

    def recover(
        self, mismatch: rec.Mismatch, observation: Observation, plan: TaskPlan, plan_markers: MarkerMap
    ) -> tuple[TaskPlan | None, str]:
        """Tell the user, record the new look and plan again; (new plan, '') or (None, why not).
        *plan_markers* is the marker map *plan* was made on."""
        policy = self.state.recovery
        with self.lock:
            self.state.recoveries += 1
            number = self.state.recoveries
            info = {"number": number, "max": policy.max_recoveries, **mismatch.data()}
            noticed = rec.noticed_text(mismatch, number, policy)
            self.transcript.say(Role.ROBOT, TurnKind.TEXT, noticed, {"recovery": info})
            self.snapshots.record(observation, "observed")
            self.snapshots.show(observation)
            planner = self.components.planner
            if self.state.goal is None:
                self.state.goal = replan.goal_to_keep(planner, plan)
                # "To where X stood" keeps the spot X stood on when the plan was made.
                self.state.spots = replan.target_spots(self.state.goal, plan_markers)
        started = time.perf_counter()
        workspace = getattr(self.components.rig.robot, "workspace", None)
        again = rec.plan_again(
            planner,
            self.state.goal,
            self.state.instruction_text,
            observation,
            mismatch,
            workspace if isinstance(workspace, Workspace) else None,
            self.state.spots,
        )
        planning_s = time.perf_counter() - started
        with self.lock:
            if again.plan is None:
                text = rec.unreachable_text(again.reason)
                data = {"recovery": {**info, "unreachable": again.reason}}
                self.transcript.say(Role.ROBOT, TurnKind.ERROR, text, data)
                return None, text
            self.state.environment, self.state.markers = again.environment, again.markers
            report, _ = self.planning.store(again.plan, planning_s, {"recovery": info})
            if not report.summary.ok:
                text = f"I stop here: the new plan fails the check ({'; '.join(report.summary.issues[:3])})."
                self.transcript.say(Role.ROBOT, TurnKind.ERROR, text, {"recovery": info})
                return None, text
            if policy.auto_approve:
                self.transcript.say(Role.ROBOT, TurnKind.TEXT, rec.new_plan_text(policy), {"recovery": info})
            return again.plan, ""

"""The parts a session is composed of, as narrow protocols.

* an :class:`Interpreter` turns a camera frame into an :class:`Observation` (the
  Environment, the marker map, the images the user is shown);
* a :class:`Planner` turns an instruction into a TaskPlan (the planning registry's);
* a :class:`PlanChecker` checks a plan symbolically and predicts environment_after.

:class:`Components` bundles them with the rig host; :mod:`leracs.session.service` builds
them from registered names.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from leracs.perception.camera import Frame
from leracs.planning.plan import TaskPlan
from leracs.planning.registry import Planner
from leracs.robot.markers import MarkerMap
from leracs.scene.environment import Environment
from leracs.session.events import CheckSummary
from leracs.session.recovery import RecoveryPolicy
from leracs.session.rig import Rig, RigHost


@dataclass
class Observation:
    """One look at the table.

    images: kind -> (H, W, 3) uint8 image; ``rgb`` (the camera image) and ``annotated``
    (marker ids drawn) at least. markers: id -> MarkerInfo (positions in m, base frame).
    """

    environment: Environment
    markers: MarkerMap
    images: dict[str, np.ndarray]
    camera: str
    source: str
    notes: list[str] = field(default_factory=list)
    seen: list[str] | None = None  # marker ids detected in this frame (None: not known)


class Interpreter(Protocol):
    """Frame -> Observation; ``detect`` draws the grounded objects (the thesis's detection view)."""

    name: str

    def observe(self, frame: Frame, rig: Rig) -> Observation: ...

    def detect(self, frame: Frame, environment: Environment) -> np.ndarray:
        """An overlay (H, W, 3) uint8 with a box, label and mask per object of *environment*."""
        ...


@dataclass
class CheckReport:
    """A check result: the summary shown and stored, and the checker's environment_after."""

    summary: CheckSummary
    predicted: Environment | None


class PlanChecker(Protocol):
    def check(self, plan: TaskPlan, environment: Environment, markers: MarkerMap | None) -> CheckReport: ...


@dataclass
class Components:
    """Everything a session needs besides its store."""

    host: RigHost
    interpreter: Interpreter
    planner: Planner
    checker: PlanChecker
    planner_name: str = "symbolic"
    recovery: RecoveryPolicy = field(default_factory=RecoveryPolicy)

    @property
    def rig(self) -> Rig:
        return self.host.rig

"""The chat session: the loop as a state machine, persisted in SQLite so nothing is lost.

:class:`~leracs.session.service.SessionService` composes a session from registered names
(robot, interpreter, planner); :class:`~leracs.session.chat.ChatSession` runs the loop;
:class:`~leracs.session.store.Store` writes every turn, image, environment, plan, check
and execution event as it happens; :mod:`leracs.session.events` holds the wire formats.
"""

from leracs.session.chat import ChatSession
from leracs.session.events import Outcome, Role, SessionDetail, SessionSummary, StepEventModel, Turn, TurnKind
from leracs.session.machine import MAX_FEEDBACK_ROUNDS, Action, Machine, SessionStateError, State
from leracs.session.rig import RIGS, Rig, RigConfig, RigHost, RobotBusyError
from leracs.session.service import ServiceConfig, SessionService
from leracs.session.store import Store, UnknownSessionError

__all__ = [
    "MAX_FEEDBACK_ROUNDS",
    "RIGS",
    "Action",
    "ChatSession",
    "Machine",
    "Outcome",
    "Rig",
    "RigConfig",
    "RigHost",
    "RobotBusyError",
    "Role",
    "ServiceConfig",
    "SessionDetail",
    "SessionService",
    "SessionStateError",
    "SessionSummary",
    "State",
    "StepEventModel",
    "Store",
    "Turn",
    "TurnKind",
    "UnknownSessionError",
]

"""The collaborators a session's turns share: its transcript, state and components, and for
running a plan also its planning turn, snapshots and lock."""

from __future__ import annotations

import threading
from dataclasses import dataclass
from typing import TYPE_CHECKING

from leracs.session.components import Components
from leracs.session.state import SessionState
from leracs.session.transcript import Transcript

if TYPE_CHECKING:  # these modules build on SessionParts
    from leracs.session.images import Snapshots
    from leracs.session.planning_turn import PlanningTurn


@dataclass(eq=False)
class SessionParts:
    """What every turn of a session works on."""

    transcript: Transcript
    state: SessionState
    components: Components


@dataclass(eq=False)
class RunParts(SessionParts):
    """What running (and recovering) a plan works on, besides the session's parts."""

    planning: PlanningTurn
    snapshots: Snapshots
    lock: threading.RLock

    def __post_init__(self) -> None:
        """Where a subclass builds what it keeps besides the parts (its dataclass
        ``__init__`` calls this)."""

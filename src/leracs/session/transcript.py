"""What a chat session says and does, written down: turns, state changes, events.

:class:`Transcript` writes each turn to the store and then tells the listeners (the web
app's WebSocket, the terminal), applies the state machine's moves and keeps the session
row up to date. Every collaborator of a session speaks through it.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from leracs.session.events import Message, Role, Turn, TurnKind
from leracs.session.machine import Action, State
from leracs.session.state import SessionState
from leracs.session.store import Store

Listener = Callable[[Message], None]


class Transcript:
    """The turns and state of session *session_id* in *store*, heard by *listeners*."""

    def __init__(self, session_id: str, store: Store, state: SessionState) -> None:
        self.session_id = session_id
        self.store = store
        self.state = state
        self.listeners: list[Listener] = []

    def allowed(self) -> list[str]:
        """The actions the state machine allows now (their names); ``approve`` only where
        there is something to approve."""
        actions = [a.value for a in self.state.machine.allowed()]
        if self.state.machine.state is State.PLAN_REVIEW and self.state.approval_blocker():
            actions.remove(Action.APPROVE.value)
        return actions

    def say(self, role: Role, kind: TurnKind, text: str, data: dict[str, Any] | None = None) -> Turn:
        """Store a turn, then tell the listeners."""
        turn = self.store.add_turn(self.session_id, role, kind, text, data)
        self.emit(Message(type="turn", session_id=self.session_id, turn=turn))
        return turn

    def emit(self, message: Message) -> None:
        for listener in list(self.listeners):
            listener(message)

    def move(self, action: Action) -> None:
        """Apply *action* to the state machine, store the new state and announce it."""
        machine = self.state.machine
        machine.apply(action)
        self.persist()
        self.emit(Message(type="state", session_id=self.session_id, state=machine.state.value, allowed=self.allowed()))

    def persist(self) -> None:
        """Write the session row (state, rounds, current environment and plan, counters)."""
        state = self.state
        self.store.update_session(
            self.session_id,
            state=state.machine.state.value,
            environment_rounds=state.machine.environment_rounds,
            plan_rounds=state.machine.plan_rounds,
            environment_id=state.environment_id,
            plan_id=state.plan_id,
            snapshots=state.snapshots,
            runs=state.runs,
        )


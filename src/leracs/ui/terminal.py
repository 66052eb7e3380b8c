"""The terminal chat (``leracs chat``), as the thesis's chat area (Fig. 17, App. 7.1).

The robot prints the environment and asks for feedback (an empty line approves, ``q``
quits), takes the instruction, prints the plan with its step instructions, asks again,
executes with a progress bar and reports the outcome; then it waits for the next
instruction. Input may be piped: each line is one answer, the end of input quits, and
the answers are echoed so the transcript reads like a conversation.

``/snapshot`` takes a new snapshot, ``/detect`` detects the markers again, and
``/reinit`` re-initialises the robot (the page's "Re-initialise robot"): while the hand
holds an object it says so and asks first; ``y`` drops the object where the arm is and
re-initialises (the page's "Drop it and re-initialise"), anything else keeps it.
"""

from __future__ import annotations

import sys
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import TextIO

from leracs.errors import LeracsError
from leracs.session.chat import ChatSession, format_plan
from leracs.session.events import Message, Outcome, Role, StepEventModel, Turn, TurnKind
from leracs.session.machine import State
from leracs.session.service import HandNotEmptyError, SessionService
from leracs.session.wording import step_for_people, turn_for_people

QUIT = {"q", "quit", "exit"}
BAR_WIDTH = 24


@dataclass
class ChatResult:
    """What a terminal conversation did."""

    session_id: str
    outcomes: list[Outcome] = field(default_factory=list)
    turns: int = 0

    @property
    def goal_reached(self) -> bool:
        return bool(self.outcomes) and self.outcomes[-1].goal_reached


class TerminalChat:
    """Runs one session of *service* over text streams (stdin/stdout by default)."""

    def __init__(
        self,
        service: SessionService,
        *,
        input_stream: TextIO | None = None,
        output: TextIO | None = None,
        echo: bool | None = None,
        show_json: bool = False,
    ) -> None:
        self.service = service
        self.input = input_stream if input_stream is not None else sys.stdin
        self.out = output if output is not None else sys.stdout
        self.echo = (not _is_tty(self.input)) if echo is None else echo
        self.show_json = show_json
        self._bar = _is_tty(self.out)
        self._lines: Iterator[str] = iter(self.input.readline, "")
        self._session_id = ""

    # ---- printing --------------------------------------------------------------------
    def say(self, text: str) -> None:
        print(text, file=self.out, flush=True)

    def show(self, turns: list[Turn]) -> None:
        """Print *turns* as the page words them (the prompts in the terminal's keys)."""
        names = self.service.object_names(self._session_id)
        for raw in turns:
            if raw.role is Role.USER:
                continue  # the user's own line is on the screen already (or echoed)
            turn = turn_for_people(raw, names, "terminal")
            if turn.kind is TurnKind.PLAN and self.show_json:
                self.say("Robot: " + _plan_json(turn))
            elif turn.kind is TurnKind.PLAN:
                self.say("Robot: " + turn.text.replace("\n", "\n       "))
            elif turn.role is Role.SYSTEM:
                self.say(f"[{turn.text}]")
            elif turn.kind is TurnKind.ERROR:
                self.say(f"Robot: (!) {turn.text}")
            else:
                self.say(f"Robot: {turn.text}")

    def ask(self) -> str | None:
        """The next answer, or None at the end of input."""
        print("You: ", end="", file=self.out, flush=True)
        try:
            line = next(self._lines)
        except StopIteration:
            print(file=self.out, flush=True)
            return None
        text = line.rstrip("\r\n")
        if self.echo:
            print(text, file=self.out, flush=True)
        return text

    def progress(self, step: StepEventModel) -> None:
        done = step.index + (1 if step.status == "done" else 0)
        filled = round(BAR_WIDTH * done / max(1, step.total))
        bar = "#" * filled + "-" * (BAR_WIDTH - filled)
        line = f"[{bar}] {done:>2}/{step.total} {step.status:<9} {step.call}"
        if step.status in ("failed", "cancelled"):
            line += f" — {step_for_people(step, self.service.object_names(self._session_id)).message}"
        if self._bar:
            finished = (step.status == "done" and done == step.total) or step.status in ("failed", "cancelled")
            end = "\n" if finished else ""
            print("\r" + line.ljust(78), end=end, file=self.out, flush=True)
        elif step.status != "running":
            self.say(line)

    # ---- the conversation ------------------------------------------------------------
    def run(self, session: ChatSession | None = None) -> ChatResult:
        """Talk until the user quits or the input ends; returns what happened."""
        chat = session or self.service.create_session()
        self._session_id = chat.id
        result = ChatResult(chat.id)
        self.show(self.service.store.turns(chat.id))
        if chat.machine.state is State.NEW:
            self.show(chat.snapshot())
        while True:
            state = chat.machine.state
            if state is State.CLOSED:
                break
            if state is State.PLAN_APPROVED:
                outcome = self._execute(chat)
                if outcome is not None:
                    result.outcomes.append(outcome)
                continue
            if state is State.NEW:
                self.show(chat.snapshot())
                continue
            answer = self.ask()
            if answer is None or answer.strip().lower() in QUIT:
                self.say("Robot: Goodbye.")
                break
            try:
                self.show(self._answer(chat, state, answer.strip()))
            except LeracsError as exc:
                self.say(f"Robot: (!) {exc}")
        result.turns = len(self.service.store.turns(chat.id))
        return result

    def _reinitialise(self, chat: ChatSession) -> None:
        """Re-initialise the robot; while the hand holds an object, ask first (the
        session-level check of :meth:`SessionService.reinitialise_robot`)."""
        try:
            self.say("Robot: " + self.service.reinitialise_robot(chat.id))
            return
        except HandNotEmptyError as exc:
            self.say(f"Robot: (!) {exc}. Drop it and re-initialise? [y/N]")
        answer = self.ask()
        if answer is not None and answer.strip().lower() in ("y", "yes"):
            self.say("Robot: " + self.service.reinitialise_robot(chat.id, release=True))
        else:
            self.say("Robot: Not re-initialised; the hand still holds it.")

    def _answer(self, chat: ChatSession, state: State, text: str) -> list[Turn]:
        if text == "/reinit":
            self._reinitialise(chat)
            return []
        if text in ("/snapshot", "/refresh"):
            return chat.snapshot()
        if text == "/detect":
            return chat.detect()
        if state is State.AWAITING_INSTRUCTION:
            if not text:
                return []
            return chat.instruction(text)
        if state is State.PLAN_REVIEW and text.startswith("/new "):
            return chat.instruction(text[5:])
        if not text and state is State.ENVIRONMENT_REVIEW:
            return chat.approve()
        if state is State.ENVIRONMENT_REVIEW:
            return self.service.say(chat.id, text)  # a correction, or an instruction that approves
        return chat.feedback(text)

    def _execute(self, chat: ChatSession) -> Outcome | None:
        shown: set[int] = set()

        def hear(message: Message) -> None:
            # Turns said during the execution (a recovery: what happened, the new look and
            # plan) are printed as they happen, between the progress lines.
            if message.type == "turn" and message.turn is not None:
                shown.add(message.turn.seq)
                self.show([message.turn])

        try:
            started = chat.start_execution()
            self.show(started)
            before = started[-1].seq
            chat.listeners.append(hear)
            try:
                outcome = self.service.host.call(lambda: chat.run_execution(self.progress))
            finally:
                chat.listeners.remove(hear)
        except LeracsError as exc:
            self.say(f"Robot: (!) {exc}")
            return None
        self.show([t for t in self.service.store.turns(chat.id, after_seq=before) if t.seq not in shown])
        if outcome.recording:
            self.say(f"recording: {chat.folder / outcome.recording}")
        return outcome


def _plan_json(turn: Turn) -> str:
    import json

    return json.dumps(turn.data.get("plan", {}), indent=2, ensure_ascii=False)


def _is_tty(stream: TextIO) -> bool:
    isatty = getattr(stream, "isatty", None)
    try:
        return bool(isatty and isatty())
    except ValueError:
        return False


__all__ = ["ChatResult", "TerminalChat", "format_plan"]

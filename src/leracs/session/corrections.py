"""Corrections of an environment in plain words, for interpreters that cannot take feedback.

The offline interpreter reads the table from markers and colours; when the user says it
got something wrong, these sentences fix the description (several may be joined with
``.``, ``;`` or ``and``):

* ``the cube is marker 4`` / ``the red cube has marker 4`` (swaps ids if another object had 4)
* ``marker 4 is the blue cube`` (renames the object with marker 4)
* ``the red cube is in the blue case`` / ``... on the yellow rectangle`` / ``... on the table``
  / ``... in the hand``; ``the fuse holder 0 is open`` / ``closed``
* ``there is no green rectangle`` / ``remove marker 5``
* ``there is a green cube with marker 7`` / ``add a green cube, marker 7``
* a whole environment as JSON replaces the description.

Objects are named by colour and kind (block matches cube and rectangle, box matches case,
drawer matches fuse holder) or by ``marker N``; a name that fits several objects is an
error listing them.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass, field

from leracs.errors import LeracsError
from leracs.scene.entities import Entity, State, StateKind
from leracs.scene.environment import Environment, table_environment

HELP = (
    "say e.g. 'the cube is marker 4', 'marker 4 is the blue cube', 'the red cube is in the blue case', "
    "'there is no green rectangle', 'there is a green cube with marker 7', or paste the environment as JSON"
)

_SYNONYMS: dict[str, tuple[str, ...]] = {
    "block": ("cube", "rectangle"),
    "blocks": ("cube", "rectangle"),
    "cubes": ("cube",),
    "box": ("case",),
    "boxes": ("case",),
    "cases": ("case",),
    "container": ("case",),
    "bin": ("case",),
    "drawer": ("fuse_holder",),
    "holder": ("fuse_holder",),
    "fuse": ("dummy_fuse",),
    "rail": ("fuse_rail",),
    "rectangles": ("rectangle",),
    "brick": ("rectangle", "cube"),
}
_FILLER = {"the", "a", "an", "this", "that", "one", "object", "thing", "actually", "no", "but", "please", "so"}
#: Verbs an instruction starts with ("put the red cube in the blue case"), never a correction.
_ACTION_WORDS = (
    "put place move sort pick push take bring stack give grab lift drop clear collect gather arrange swap "
    "empty fill return tidy organise organize separate group insert transfer carry"
)
_ACTION_VERBS = frozenset(_ACTION_WORDS.split())
_MARKER = r"(?:marker|id|marker\s+id|aruco)\s*[:#=]?\s*\"?(\d+)\"?"


class EnvironmentFeedbackError(LeracsError):
    """A correction that cannot be applied; the message says why and what is understood."""


@dataclass
class Revision:
    """The corrected environment and what changed, one line per change."""

    environment: Environment
    changes: list[str] = field(default_factory=list)


def revise_environment(environment: Environment, feedback: str) -> Revision:
    """Apply *feedback* (sentences as above, or environment JSON) to *environment*."""
    text = feedback.strip()
    if not text:
        raise EnvironmentFeedbackError(f"empty feedback; {HELP}")
    if "{" in text:
        replaced = Environment.loads(text)
        return Revision(replaced, ["the environment was replaced by the one given"])
    editor = _Editor(environment)
    for sentence in _sentences(text):
        editor.apply(sentence)
    if not editor.changes:
        raise EnvironmentFeedbackError(f"nothing to change in {feedback!r}; {HELP}")
    return Revision(editor.build(), editor.changes)


def reads_as_correction(feedback: str) -> bool:
    """Whether *feedback* has the form of a correction (a sentence above, or JSON), whether
    or not it fits the environment; an instruction ("put the red cube in the blue case") has not."""
    text = feedback.strip()
    if "{" in text:
        return True
    first = re.match(r"\s*(?:please\s+|now\s+|then\s+)*([a-z']+)", text.lower())
    if first is not None and first.group(1) in _ACTION_VERBS:
        return False
    patterns = [pattern for pattern, _ in _Editor(table_environment([], {})).rules()]
    return any(re.fullmatch(p, re.sub(r"\s+", " ", s).strip()) for s in _sentences(text) for p in patterns)


def _sentences(text: str) -> list[str]:
    parts = re.split(r"[.;!\n]+|,?\s+and\s+(?=(?:the|marker|there|remove|add|a|an)\b)", text.lower())
    return [p.strip(" ,") for p in parts if p and p.strip(" ,")]


class _Editor:
    def __init__(self, environment: Environment) -> None:
        self.assets = list(environment.assets)
        self.asset_states = dict(environment.asset_states)
        self.objects = list(environment.objects)
        self.states: dict[str, State] = dict(environment.object_states)
        self.changes: list[str] = []

    # ---- resolving names -----------------------------------------------------------
    def find(self, words: str) -> Entity:
        """The one object *words* names ("the red cube", "marker 3", "block 4")."""
        words = words.strip().strip("\"'`")
        marker = re.search(
            r"(?:\b"
            + _MARKER
            + r")|\((?:id\s*)?(\d+)\)|\b(?:cube|block|case|box|rectangle|holder|drawer|fuse)\s+(\d+)\b",
            words,
        )
        marker_id = next((g for g in marker.groups() if g), None) if marker else None
        if marker_id is not None:
            found = [o for o in self.objects if o.marker_id == marker_id]
            if not found:
                known = ", ".join(sorted(o.marker_id for o in self.objects if o.marker_id)) or "none"
                raise EnvironmentFeedbackError(f"no object has marker {marker_id}; markers: {known}")
            return found[0]
        if words in ("table", "the table"):
            return Entity(name="table")
        tokens = [t for t in re.findall(r"[a-z_]+", words) if t not in _FILLER]
        if not tokens:
            raise EnvironmentFeedbackError(f"which object is {words!r}? {HELP}")
        matches = [o for o in self.objects if _matches(o, tokens)]
        if len(matches) == 1:
            return matches[0]
        if not matches:
            names = ", ".join(str(o) for o in self.objects)
            raise EnvironmentFeedbackError(f"no object fits {words!r}; objects: {names}")
        raise EnvironmentFeedbackError(
            f"{words!r} fits {len(matches)} objects ({', '.join(str(o) for o in matches)}); "
            "name its colour or its marker"
        )

    def _replace(self, old: Entity, new: Entity) -> None:
        self.objects = [new if o == old else o for o in self.objects]
        state = self.states.pop(str(old), None)
        if state is not None:
            self.states[str(new)] = state
        for key, value in list(self.states.items()):
            if value.target == old:
                self.states[key] = State(kind=value.kind, target=new)

    # ---- sentences -----------------------------------------------------------------
    def apply(self, sentence: str) -> None:
        s = re.sub(r"\s+", " ", sentence).strip()
        for pattern, handler in self.rules():
            match = re.fullmatch(pattern, s)
            if match:
                handler(match)
                return
        raise EnvironmentFeedbackError(f"cannot read {sentence!r}; {HELP}")

    def rules(self) -> list[tuple[str, Callable[[re.Match[str]], None]]]:
        return [
            (r"(?:there is no|there's no|remove|delete|forget) (?P<what>.+?)(?: on the table)?", self._remove),
            (r"(?P<what>.+?) (?:is not there|is missing|does not exist|is gone)", self._remove),
            (
                r"(?:there is|there's|add|i see|you missed) (?:also )?(?P<name>.+?)(?:,| with| that has| having)? "
                + _MARKER.replace("(\\d+)", "(?P<marker>\\d+)")
                + r"(?: on the table)?",
                self._add,
            ),
            (
                r"(?P<what>.+?) (?:is|=) (?:actually )?(?:" + _MARKER.replace("(\\d+)", "(?P<marker>\\d+)") + r")",
                self._set_marker,
            ),
            (
                r"(?P<what>.+?) (?:has|carries|wears|got) (?:the )?" + _MARKER.replace("(\\d+)", "(?P<marker>\\d+)"),
                self._set_marker,
            ),
            (
                r"(?P<what>.+?) is (?:in|inside|within) (?:the )?(?:robot'?s? )?(?:hand|gripper)",
                self._held,
            ),
            (r"(?P<what>.+?) (?:is|are|stands|lies) (?:in|inside|within) (?P<target>.+)", self._inside),
            (r"(?P<what>.+?) (?:is|stands|lies|sits) (?:on top of|on|upon) (?P<target>.+)", self._on),
            (r"(?P<what>.+?) is (?P<state>open|opened|closed|shut)", self._open_closed),
            (r"(?:" + _MARKER.replace("(\\d+)", "(?P<marker>\\d+)") + r") (?:is|=) (?P<name>.+)", self._rename),
        ]

    def _remove(self, m: re.Match[str]) -> None:
        entity = self.find(m.group("what"))
        if entity not in self.objects:
            raise EnvironmentFeedbackError(f"{entity} is not an object that can be removed")
        self.objects.remove(entity)
        self.states.pop(str(entity), None)
        for key, value in list(self.states.items()):
            if value.target == entity:
                self.states[key] = State.on(Entity(name="table"))
        self.changes.append(f"removed {entity}")

    def _add(self, m: re.Match[str]) -> None:
        marker = m.group("marker")
        if any(o.marker_id == marker for o in self.objects):
            raise EnvironmentFeedbackError(
                f"marker {marker} is taken already; say 'marker {marker} is the ...' to rename it"
            )
        entity = Entity(name=_entity_name(m.group("name")), marker_id=marker)
        self.objects.append(entity)
        self.states[str(entity)] = State.on(Entity(name="table"))
        self.changes.append(f"added {entity} on the table")

    def _set_marker(self, m: re.Match[str]) -> None:
        entity = self._find_by_name(m.group("what"))
        marker = m.group("marker")
        if entity.marker_id == marker:
            self.changes.append(f"{entity} has marker {marker} already")
            return
        other = next((o for o in self.objects if o.marker_id == marker), None)
        renamed = Entity(name=entity.name, marker_id=marker)
        if other is not None:
            swapped = Entity(name=other.name, marker_id=entity.marker_id)
            self._replace(other, Entity(name=other.name, marker_id="__swap__"))
            self._replace(entity, renamed)
            self._replace(Entity(name=other.name, marker_id="__swap__"), swapped)
            self.changes.append(
                f"{entity.name} now has marker {marker}; {other.name} now has marker {entity.marker_id}"
            )
        else:
            self._replace(entity, renamed)
            self.changes.append(f"{entity.name} now has marker {marker}")

    def _find_by_name(self, words: str) -> Entity:
        """Like find(), but a marker number in the words is not the object's id here."""
        tokens = [t for t in re.findall(r"[a-z_]+", words) if t not in _FILLER]
        matches = [o for o in self.objects if tokens and _matches(o, tokens)]
        if len(matches) == 1:
            return matches[0]
        return self.find(words)

    def _rename(self, m: re.Match[str]) -> None:
        marker = m.group("marker")
        old = next((o for o in self.objects if o.marker_id == marker), None)
        if old is None:
            raise EnvironmentFeedbackError(
                f"no object has marker {marker}; say 'there is a ... with marker {marker}' to add one"
            )
        new = Entity(name=_entity_name(m.group("name")), marker_id=marker)
        self._replace(old, new)
        self.changes.append(f"marker {marker} is {new.name} (was {old.name})")

    def _set_state(self, entity: Entity, state: State) -> None:
        if entity not in self.objects:
            raise EnvironmentFeedbackError(f"{entity} is not an object; states are set on objects")
        self.states[str(entity)] = state
        self.changes.append(f"{entity} is {state}")

    def _held(self, m: re.Match[str]) -> None:
        self._set_state(self.find(m.group("what")), State.held())

    def _inside(self, m: re.Match[str]) -> None:
        target = self.find(m.group("target"))
        self._set_state(self.find(m.group("what")), State.inside(target))

    def _on(self, m: re.Match[str]) -> None:
        target = self.find(m.group("target"))
        self._set_state(self.find(m.group("what")), State.on(target))

    def _open_closed(self, m: re.Match[str]) -> None:
        kind = StateKind.OPEN if m.group("state").startswith("open") else StateKind.CLOSED
        self._set_state(self.find(m.group("what")), State(kind=kind))

    def build(self) -> Environment:
        keys = {str(o) for o in self.objects}
        return Environment(
            assets=self.assets,
            asset_states=self.asset_states,
            objects=self.objects,
            object_states={k: v for k, v in self.states.items() if k in keys},
        )


def _matches(entity: Entity, tokens: list[str]) -> bool:
    parts = entity.name.split("_")
    for token in tokens:
        wanted = _SYNONYMS.get(token, (token,))
        if not any(w == entity.name or w == entity.kind or w in parts for w in wanted):
            return False
    return True


def _entity_name(words: str) -> str:
    tokens = [t for t in re.findall(r"[a-z]+", words.lower()) if t not in _FILLER]
    if not tokens:
        raise EnvironmentFeedbackError(f"what is {words!r}? name it by colour and kind, e.g. 'a green cube'")
    mapped = [{"block": "cube", "box": "case"}.get(t, t) for t in tokens]
    return "_".join(mapped)

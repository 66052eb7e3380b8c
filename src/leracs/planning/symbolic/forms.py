"""Instructions written as a form or a work order, put in words before the text is read:
"TASK: transfer / OBJ: red cube / DEST: red case" -> "transfer the red cube into the red
case"; "WO-12: OBJ blue cube -> DEST red case; OBJ red cube -> DEST blue case" -> two steps.

A field is a key of ``forms.KEYS`` in ``lexicon.json`` followed by ":" (or, after another
field, by its value alone); a text is a form only when it has an object field and one more.
A new object field starts a new step. Fields that say nothing about the task (a ticket
number, a priority) are left out."""

from __future__ import annotations

import re

from leracs.planning.symbolic import lexicon
from leracs.planning.symbolic.lexicon import VERBS

#: Field names -> what they give: object, destination, support, action, direction, distance, or "" (nothing).
_KEYS: dict[str, str] = lexicon.word_map("forms.KEYS")
_FIELD = re.compile(
    r"(?<![\w])(" + "|".join(sorted(map(re.escape, _KEYS), key=len, reverse=True)) + r")(?:[\s-]*\d+)?\s*(:|=|\s)\s*",
    re.IGNORECASE,
)
#: Between fields: a line break, a bar, a slash, a semicolon or an arrow.
_SEPARATOR = re.compile(r"\s*(?:\n|\||/|;|->|=>|→|\.\s)\s*")
_DETERMINED = re.compile(r"^(?:the|a|an|#|marker|holder|case|\d)", re.IGNORECASE)


def _the(value: str) -> str:
    return value if _DETERMINED.match(value) else f"the {value}"


def _step(fields: dict[str, str]) -> str:
    action = fields.get("action", "").lower().split()
    verb = " ".join(action[:2] if action[1:2] == ["over"] else action[:1]) if action and action[0] in VERBS else ""
    if "object" not in fields:  # "TASK: open holder / TARGET: middle fuse holder"
        place = fields.get("destination") or fields.get("target")
        return f"{verb} {_the(place)}" if verb and place else ""
    said = [verb or ("push" if "direction" in fields else "put"), _the(fields["object"])]
    if "destination" not in fields and "target" in fields:
        if not verb:
            return ""  # "object=red cube, target=blue case": into it, or pushed to it? asked
        fields = {**fields, "destination": fields["target"]}
    if "destination" in fields:
        said.append(f"into {_the(fields['destination'])}")
    if "support" in fields:
        said.append(f"onto {_the(fields['support'])}")
    said += [fields[k] for k in ("direction", "distance") if k in fields]
    return " ".join(said)


def in_words(text: str) -> str:
    """*text* with a form put in words (unchanged when it is no form)."""
    # a field is "key:" or a key in capitals ("OBJ blue cube"), not the word in a sentence
    found = [m for m in _FIELD.finditer(text) if m.group(2) in ":=" or m.group(1).isupper()]
    roles = [_KEYS[m.group(1).lower()] for m in found]
    if not ("object" in roles or ("action" in roles and {"destination", "target"} & set(roles))) or len(set(roles)) < 2:
        return text
    steps: list[dict[str, str]] = []
    for k, match in enumerate(found):
        end = found[k + 1].start() if k + 1 < len(found) else len(text)
        value = _SEPARATOR.split(text[match.end() : end].strip(" .,"))[0].strip(" .,")
        role = roles[k]
        if role == "object" and (not steps or "object" in steps[-1]):
            steps.append({})
        if not steps:
            steps.append({})
        if role and value:
            steps[-1].setdefault(role, value)
    if len(steps) > 1 and "object" not in steps[0] and "action" in steps[0] and "destination" not in steps[0]:
        steps[1].setdefault("action", steps[0]["action"])  # "TASK: push" before the first object
        steps = steps[1:]
    said = [s for s in (_step(fields) for fields in steps) if s]
    return ". ".join(said) + "." if said else text

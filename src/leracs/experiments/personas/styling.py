"""Composing a persona's instruction from a scenario's goal instruction, in the style of its
category (a saboteur's extras and wrong ids, a child's words, an expert's marker ids)."""

from __future__ import annotations

import random
import re

from leracs.experiments.personas.models import PersonaCategory
from leracs.experiments.personas.profile_data import PROFILES, phrases
from leracs.scene.entities import Entity
from leracs.scene.environment import Environment

# ---- composing instructions ----------------------------------------------------------------
_COLOURS = ("red", "blue", "yellow", "green")
_KIND_WORDS: dict[str, tuple[str, ...]] = {
    "block": ("cube", "rectangle"),
    "cube": ("cube",),
    "rectangle": ("rectangle",),
    "case": ("case",),
    "box": ("case",),
}


def _clean(goal: str) -> str:
    text = " ".join(goal.strip().split()).rstrip(".")
    return text[0].lower() + text[1:] if text else text


def _own_colour(subject: str, text: str) -> str:
    colour = next((c for c in _COLOURS if re.search(rf"\b{c}\b", subject)), None)
    return re.sub(r"the case of its own colou?r", f"the {colour} case", text) if colour else text


def _definite_block(subject: str, environment: Environment | None) -> str:
    """``the block`` when several blocks stand on the table is ``one of the blocks``."""
    if subject.strip() not in ("the block", "the cube") or environment is None:
        return subject
    blocks = [o for o in environment.objects if o.kind in ("cube", "rectangle")]
    return "one of the blocks" if len(blocks) > 1 else subject


def _one_request(part: str, environment: Environment | None) -> str:
    rules: list[tuple[str, str]] = [
        (r"^the robot needs to hand you (?P<x>.+)$", "hand me {x}"),
        (
            r"^(?:only )?(?P<x>.+?) with the colou?rs of the cases needs? to be standing in the corresponding cases$",
            "put {x} with the colours of the cases in the cases of the same colour",
        ),
        (r"^each (?P<x>.+?) has to be standing in a separate case$", "put each {x} in a separate case"),
        (r"^(?P<x>.+?) needs? to be standing in place of (?P<y>.+)$", "move {x} to where {y} is"),
        (r"^(?P<x>.+?) needs? to be forming a tower with (?P<y>.+?) as the top$", "TOWER_TOP"),
        (r"^(?P<x>.+?) needs? to be forming a tower$", "TOWER"),
        (r"^(?P<x>.+?) needs? to be standing in (?P<y>.+)$", "put {x} in {y}"),
    ]
    for pattern, template in rules:
        match = re.match(pattern, part)
        if not match:
            continue
        groups = {k: v.strip() for k, v in match.groupdict().items()}
        if template == "TOWER_TOP":
            top = groups["y"]
            rest = re.sub(rf"\b(?:and )?{re.escape(top.removeprefix('the '))}\b", "", groups["x"]).strip()
            rest = re.sub(r"\s+and$", "", rest).strip()
            base = "the other block" if rest in ("the two blocks", "the", "") else rest
            return f"put {top} on top of {base}"
        if template == "TOWER":
            if groups["x"] in ("the two blocks", "the blocks"):
                return "put one of the blocks on top of the other block"
            return f"stack {groups['x']} into a tower"
        groups["x"] = _definite_block(groups["x"], environment)
        text = template.format(**groups)
        return _own_colour(groups["x"], text)
    return f"make sure that {part}"


def goal_request(goal_instruction: str, environment: Environment | None = None) -> str:
    """The goal instruction as a plain request, lower-case, without a final stop:
    ``The robot needs to hand you one of the blocks.`` -> ``hand me one of the blocks``."""
    text = _clean(goal_instruction)
    parts = re.split(r",? and (?=each )", text)
    return " and ".join(_one_request(p.strip(), environment) for p in parts if p.strip())


_DEFINITE = re.compile(r"\bthe (?P<colour>red|blue|yellow|green) (?P<kind>block|cube|case|box|rectangle)\b")


def _entity_for(colour: str, kind: str, environment: Environment | None) -> Entity | None:
    if environment is None:
        return None
    kinds = _KIND_WORDS.get(kind, (kind,))
    found = [o for o in environment.objects if o.colour == colour and o.kind in kinds and o.marker_id]
    return found[0] if len(found) == 1 else None


def _with_ids(text: str, environment: Environment | None, form: str, rng: random.Random, share: float) -> str:
    """Add each named object's marker id (``form`` holds ``{id}``), each with probability *share*."""

    def add(match: re.Match[str]) -> str:
        entity = _entity_for(match.group("colour"), match.group("kind"), environment)
        if entity is None or rng.random() >= share:
            return match.group(0)
        return match.group(0) + form.format(id=entity.marker_id)

    return _DEFINITE.sub(add, text)


def _child_words(text: str) -> str:
    text = re.sub(r"\bcubes\b", "blocks", text)
    text = re.sub(r"\bcube\b", "block", text)
    text = re.sub(r"\bcases\b", "boxes", text)
    return re.sub(r"\bcase\b", "box", text)


def _wrong_id(environment: Environment | None, rng: random.Random) -> str:
    taken = set(environment.marker_ids()) if environment is not None else set()
    choices = [str(n) for n in range(6, 21) if str(n) not in taken]
    return rng.choice(choices)


_SABOTEUR_OPENINGS = phrases("saboteur_openings")
_SABOTEUR_EXTRAS = phrases("saboteur_extras")
_CHILD_ENDINGS = phrases("child_endings")
_EXPERT_DETAILS = phrases("expert_details")


def styled_instruction(
    category: PersonaCategory,
    request: str,
    environment: Environment | None,
    rng: random.Random,
    *,
    disrupt: bool = True,
) -> str:
    """*request* (from :func:`goal_request`) said the way *category* says things.

    With *disrupt* a saboteur also sabotages: a wrong marker id, an extra action, or both.
    """
    behaviour = PROFILES[category].behaviour
    if category is PersonaCategory.CHILD:
        return f"Hey robot, can you {_child_words(request)}? {rng.choice(_CHILD_ENDINGS)}"
    if category is PersonaCategory.TECHNICIAN_EXPERT:
        body = _with_ids(request.replace(" block", " cube"), environment, " (marker_id: {id})", rng, behaviour.uses_ids)
        return f"Robot, please {body}. {rng.choice(_EXPERT_DETAILS)}"
    if category is PersonaCategory.TECHNICIAN_NEWCOMER:
        body = _with_ids(request, environment, " with the number '{id}'", rng, behaviour.uses_ids)
        return f"Robot, can you please {body}?"
    if category is PersonaCategory.AVERAGE:
        return rng.choice((f"Robot, please {request}.", f"Hey robot, can you {request}?"))
    body = _with_ids(request, environment, ' (marker_id: "{id}")', rng, behaviour.uses_ids if disrupt else 0.0)
    if not disrupt:
        return f"Robot, {body}."
    tricks = rng.sample(("wrong_id", "extra", "opening"), k=rng.choice((1, 2)))
    if "wrong_id" in tricks:
        match = _DEFINITE.search(body)
        if match is not None:
            end = match.end()
            shown = re.match(r' \(marker_id: "\d+"\)', body[end:])
            tail = body[end + (shown.end() if shown else 0) :]
            body = body[:end] + f' (marker_id: "{_wrong_id(environment, rng)}")' + tail
        else:
            tricks.append("extra")
    if "extra" in tricks:
        body = f"{body}, {rng.choice(_SABOTEUR_EXTRAS)}"
    text = f"{body[0].upper()}{body[1:]}."
    if "opening" in tricks:
        text = f"{rng.choice(_SABOTEUR_OPENINGS)} {text}"
    return text



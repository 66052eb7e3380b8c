"""Short edits of a goal, read from one sentence of feedback on a plan.

Each function takes one cleaned sentence (lower case, openers such as "no," and "sorry"
gone) and the goal's literals, and returns the edited literals, or None when the sentence
is not that kind of edit:

* :func:`stack_order` -- "red on top", "the blue one at the bottom" (the one tower of the goal);
* :func:`other` -- "use the other case", "the other cube" (the one object of that kind swapped);
* :func:`destination` -- "no, into the blue case", "it should be on the red cube";
* :func:`too` -- "the yellow rectangle too" (the last literal again, for another object);
* :mod:`.removals` -- steps left out or in another order ("skip the push", "blue first").

Objects are read by the symbolic planner's noun phrases (:mod:`.phrases`, :mod:`.references`).
"""

from __future__ import annotations

import re

from leracs.planning.goal import AtPositionOf, Beside, GoalLiteral, HandOver, Hold, Inside, OnTop, PushToward
from leracs.planning.symbolic.discourse import with_kind
from leracs.planning.symbolic.goal_edits.objects import (
    Literals,
    alternatives,
    goal_ids,
    ids_of,
    replace_id,
    same_role,
    terminal_last,
    with_focus,
)
from leracs.planning.symbolic.language import read_instruction
from leracs.planning.symbolic.lexicon import EDIT_LEAD_WORDS, normalise, phrase_tuple, tokenize, word_tuple
from leracs.planning.symbolic.lexicon import EDIT_PATTERNS as _P
from leracs.planning.symbolic.phrases import parse_np
from leracs.planning.symbolic.references import _described, describe_id
from leracs.robot.markers import MarkerMap
from leracs.robot.symbolic import capacity
from leracs.scene.environment import Environment

_PREPOSITION = r"(?P<prep>into|inside|in|onto|on top of|on|to)"
#: Tails that insist on what a correction said ("yellow one I am telling", "the blue one I said").
INSISTING_TAILS = phrase_tuple("goal_edits.INSISTING_TAILS")


def without_tails(text: str, tails: tuple[tuple[str, ...], ...]) -> str:
    """*text* without one of *tails* at its end."""
    words = text.split()
    for tail in tails:
        if len(words) > len(tail) and tuple(w.strip(",.!") for w in words[-len(tail) :]) == tail:
            return " ".join(words[: -len(tail)]).rstrip(" ,")
    return text


def stack_order(text: str, literals: Literals, env: Environment, markers: MarkerMap | None) -> Literals | None:
    match = _P["stack"].match(text)
    towers = [lit for lit in literals if isinstance(lit, OnTop)]
    if match is None or len(towers) != 1:
        return None
    tower = towers[0]
    members = list(dict.fromkeys(tower.object + tower.support))
    chosen = ids_of(match.group("np"), env, markers, members)
    if len(chosen) != 1:
        return None
    rest = [m for m in members if m != chosen[0]]
    if not rest:
        return None
    top = match.group("where") in ("on top", "at the top")
    edited = OnTop(object=chosen, support=rest) if top else OnTop(object=rest, support=chosen)
    return [edited if lit is tower else lit for lit in literals]


def flip(text: str, literals: Literals, env: Environment, markers: MarkerMap | None) -> Literals | None:
    """ "the other way round": the one tower of the goal upside down."""
    towers = [lit for lit in literals if isinstance(lit, OnTop)]
    if _P["flip"].match(text) is None or len(towers) != 1:
        return None
    tower = towers[0]
    flipped = OnTop(object=list(tower.support), support=list(tower.object))
    return [flipped if lit is tower else lit for lit in literals]


def restack(text: str, literals: Literals, env: Environment, markers: MarkerMap | None) -> Literals | None:
    """ "red on blue" where the goal stacks blue on red: that tower the other way round (also
    after "i said it backwards: ...")."""
    lead = _P["backwards_lead"].match(text)
    said = read_instruction(lead.group("rest") if lead else text, env, markers).goal.literals
    if len(said) != 1 or not isinstance(said[0], OnTop):
        return None
    new = said[0]
    for lit in literals:
        if isinstance(lit, OnTop) and set(lit.object) == set(new.support) and set(lit.support) == set(new.object):
            return [new if other is lit else other for other in literals]
    return None


def restate(text: str, literals: Literals, env: Environment, markers: MarkerMap | None) -> Literals | None:
    """ "blue block in the blue tray" on a goal that puts the blue block elsewhere: a sentence
    that reads as a task for objects the goal already moves replaces their steps."""
    if re.match(r"^(?:and|also|then|too)\b", text):
        return None
    said = read_instruction(text, env, markers).goal.literals
    if not said or any(len(lit.slots().get("object", [])) != 1 for lit in said):
        return None
    out = list(literals)
    for new in said:
        old = [k for k, lit in enumerate(out) if lit.slots().get("object") == new.slots()["object"]]
        if len(old) != 1 or out[old[0]] == new:
            return None
        out[old[0]] = new
    return terminal_last(out)


def about_it(text: str, literals: Literals, env: Environment, markers: MarkerMap | None) -> Literals | None:
    """ "actually, give it to me" (the task for the one moved object replaced) or "then give it
    to me" (a task for it added), where "it" is the one object the goal moves."""
    if not re.search(r"\bit\b", text):
        return None
    moved = list(dict.fromkeys(m for lit in literals for m in lit.slots().get("object", [])))
    if len(moved) != 1:
        return None
    replace = _P["instead"].search(text) is not None
    add = _P["after"].match(text) is not None
    if replace == add:
        return None
    body = _P["after"].sub("", _P["instead"].sub("", text)).strip(" ,")
    said = read_instruction(with_focus(body, moved, env), env, markers).goal.literals
    if not said or any(lit.slots().get("object", []) != moved for lit in said):
        return None
    if replace:
        kept = [lit for lit in literals if moved[0] not in lit.slots().get("object", [])]
        return terminal_last(kept + list(said))
    return terminal_last(literals + [lit for lit in said if lit not in literals])


def other(text: str, literals: Literals, env: Environment, markers: MarkerMap | None) -> Literals | None:
    match = _P["other"].match(text)
    if match is None:
        return None
    tokens = tokenize(normalise("the " + match.group("kind")))
    np, _ = parse_np(tokens, 0)
    if np is None or np.kind in (None, "thing"):
        return None
    kind_ids = [str(e.marker_id) for e in _described(np, list(env.objects)) if e.marker_id is not None]
    used = [m for m in goal_ids(literals) if m in kind_ids]
    spare = [m for m in kind_ids if m not in used]
    if len(used) != 1 or len(spare) != 1:
        return None
    return replace_id(literals, used[0], spare[0])


def other_swaps(text: str, literals: Literals, env: Environment) -> list[tuple[str, str]] | None:
    """ "the other one": each (old, new) it may mean, an object of the goal for the one other
    object of its kind; "the other cube": each cube of the goal for each cube it does not use
    (None when *text* is not that)."""
    named = _P["other"].match(text)
    if named is not None:
        return _other_of_kind(named.group("kind"), literals, env)
    if _P["other_one"].match(text) is None:
        return None
    swaps = []
    for old in goal_ids(literals):
        spare = alternatives([old], env, literals)
        if len(spare) == 1:
            swaps.append((old, spare[0]))
    return swaps


def _other_of_kind(kind: str, literals: Literals, env: Environment) -> list[tuple[str, str]] | None:
    """(old, new) for each object of *kind* in the goal and each one of that kind it does not use."""
    np, _ = parse_np(tokenize(normalise("the " + kind)), 0)
    if np is None or np.kind in (None, "thing"):
        return None
    kind_ids = [str(e.marker_id) for e in _described(np, list(env.objects)) if e.marker_id is not None]
    used = [m for m in goal_ids(literals) if m in kind_ids]
    return [(old, new) for old in used for new in kind_ids if new not in used]


def destination(
    text: str, literals: Literals, env: Environment, markers: MarkerMap | None, focus: list[str]
) -> Literals | None:
    """ "into the blue case": the one moved object's destination replaced."""
    words = text.replace(",", " ").split()
    for k, word in enumerate(words):
        if not re.fullmatch(_PREPOSITION, word) and " ".join(words[k : k + 3]) != "on top of":
            continue
        if any(w not in EDIT_LEAD_WORDS for w in words[:k]):
            return None
        size = 3 if " ".join(words[k : k + 3]) == "on top of" else 1
        prep = " ".join(words[k : k + size])
        phrase = " ".join(w for w in words[k + size :] if w not in ("instead", "rather", "please"))
        target = ids_of(phrase, env, markers)
        if phrase in ("it", "that one", "that") and len(literals) == 1:
            target = literals[0].slots().get("target", [])  # "next to the blue cube" - "no, on top of it"
        if len(target) != 1:
            return None
        return _move_to(literals, target[0], prep, env, focus)
    return None


def _move_to(literals: Literals, target: str, prep: str, env: Environment, focus: list[str]) -> Literals | None:
    entity = env.by_marker(target)
    if entity is None:
        return None
    into = prep in ("into", "inside", "in") or (prep == "to" and capacity(entity) is not None)
    moving = [i for i, lit in enumerate(literals) if isinstance(lit, Inside | OnTop | HandOver | Hold)]
    if not moving and len(literals) == 1 and isinstance(literals[0], Beside | AtPositionOf | PushToward):
        moving = [0]  # "push it next to the blue cube" - "no, on top of it": placed, not pushed
    if len(moving) > 1:
        moving = [i for i in moving if set(literals[i].slots().get("object", [])) & set(focus)] or moving
        at_kind = [
            i
            for i in moving
            if any(
                (e := env.by_marker(m)) is not None and e.kind == entity.kind
                for m in literals[i].slots().get("container", []) + literals[i].slots().get("support", [])
            )
        ]
        moving = at_kind if len(at_kind) == 1 else moving
    if len(moving) > 1 and len({_place_of(literals[i]) for i in moving}) == 1 and _place_of(literals[moving[0]]):
        pass  # every object goes to the one place corrected ("no, into the blue case"): all of them move
    elif len(moving) != 1:
        return None
    if into and capacity(entity) is None:
        return None
    out = list(literals)
    for i in moving:
        obj = literals[i].slots()["object"]
        if target in obj:
            return None
        out[i] = Inside(object=obj, container=[target]) if into else OnTop(object=obj, support=[target])
    return terminal_last(out)


def _place_of(lit: GoalLiteral) -> tuple[str, ...]:
    """Where *lit* puts its objects: its container or support ids (() for a hand-over)."""
    slots = lit.slots()
    return tuple(sorted(slots.get("container", []) + slots.get("support", [])))


def swap(text: str, literals: Literals, env: Environment, markers: MarkerMap | None) -> Literals | None:
    """ "not the red case, the blue case", "not the red one the yellow one", "not green, yellow
    one I am telling": one object of the goal for another."""
    text = without_tails(text, INSISTING_TAILS)
    match = _P["swap"].match(text)
    if match is not None:
        found = _swapped(match.group("old"), match.group("new"), literals, env, markers)
        if found is None:
            return _group_swap(match.group("old"), match.group("new"), literals, env, markers)
        return replace_id(literals, *found)
    rest = re.match(r"^not\s+(.+)$", text)
    if rest is None or _one_np(rest.group(1)):
        return None  # "not the red cube": one object out, not one for another
    words = rest.group(1).split()
    swaps = {
        found
        for k in range(1, len(words))
        if (found := _swapped(" ".join(words[:k]), " ".join(words[k:]), literals, env, markers)) is not None
    }
    return replace_id(literals, *swaps.pop()) if len(swaps) == 1 else None


def _one_np(text: str) -> bool:
    tokens = [t for t in tokenize(normalise(text)) if t.text != ","]
    np, end = parse_np(tokens, 0)
    return np is not None and end == len(tokens)


_BARE = re.compile(r"^(?:in|into|inside|on|onto|to|on top of)\s+")


def _swapped(
    old_said: str, new_said: str, literals: Literals, env: Environment, markers: MarkerMap | None
) -> tuple[str, str] | None:
    """(old, new) where *old_said* names one object of the goal and *new_said* one object that
    can take its part."""
    old = ids_of(_BARE.sub("", old_said.strip(" ,")), env, markers, goal_ids(literals))
    new_said = re.sub(r"^(?:but|rather|it is|it should be)\s+", "", new_said.strip(" ,"))
    new = ids_of(_BARE.sub("", new_said), env, markers)
    if len(old) == 1:
        new = [m for m in new if m != old[0] and same_role(old[0], m, env)]
    if len(old) != 1 or len(new) != 1:
        return None
    return old[0], new[0]


def _group_swap(
    old_said: str, new_said: str, literals: Literals, env: Environment, markers: MarkerMap | None
) -> Literals | None:
    """ "not the cubes, only the rectangles": as many objects of the goal for as many others
    that can take their parts, in the order the table lists them (None unless that fits)."""
    moved = [m for lit in literals for m in lit.slots().get("object", [])]
    old = [m for m in ids_of(_BARE.sub("", old_said.strip(" ,")), env, markers, goal_ids(literals)) if m in moved]
    new_said = re.sub(r"^(?:but|rather|only|just|it is|it should be)\s+", "", new_said.strip(" ,"))
    new = [m for m in ids_of(_BARE.sub("", new_said), env, markers) if m not in moved]
    if len(old) < 2 or len(new) != len(old) or not all(same_role(a, b, env) for a, b in zip(old, new, strict=True)):
        return None
    for a, b in zip(old, new, strict=True):
        literals = replace_id(literals, a, b)
    return literals


def meant(text: str, literals: Literals, env: Environment, markers: MarkerMap | None) -> Literals | None:
    """ "I meant the blue one": the one object *text* may name that is not in the goal and can
    take the part of exactly one object of the goal (a cube for a cube, a case for a case)."""
    swaps = meant_swaps(text, literals, env, markers)
    if swaps is None or len(swaps) != 1:
        return None
    return replace_id(literals, *swaps[0])


def meant_swaps(
    text: str, literals: Literals, env: Environment, markers: MarkerMap | None
) -> list[tuple[str, str]] | None:
    """The (old, new) swaps a bare noun phrase of feedback may mean (None: *text* is not one)."""
    match = _P["meant"].match(text)
    if match is None:
        return None
    used = goal_ids(literals)
    found = ids_of(match.group("np"), env, markers)
    if not found:
        return None
    named = [m for m in found if m not in used]
    other = re.search(r"\bother\b", match.group("np")) is not None  # "the other one" names every object
    if not other and any(same_role(m, n, env) for m in found if m in used for n in named):
        return []  # "the long one" where the goal's rectangle is long too: it says the plan is right
    return [(old, new) for new in named for old in used if same_role(old, new, env)]


def choose(text: str, literals: Literals, env: Environment, markers: MarkerMap | None) -> Literals | None:
    """ "the yellow one" on a goal that leaves a choice (one of the rectangles): the choice made."""
    match = _P["meant"].match(text)
    if match is None:
        return None
    phrase = match.group("np")
    named = set(ids_of(phrase, env, markers))
    out: Literals = []
    changed = False
    for lit in literals:
        update = {}
        for slot, ids in lit.slots().items():
            kept = [m for m in ids if m in named]
            if len(ids) > 1 and not kept:  # "the one on the right" for a choice among cases: the case there
                kept = [m for m in ids_of(with_kind(phrase, describe_id(ids[0], env)), env, markers) if m in ids]
            if len(ids) > 1 and kept and len(kept) < len(ids):
                update[slot] = kept
        changed = changed or bool(update)
        out.append(lit.model_copy(update=update) if update else lit)
    return out if changed else None


def rechoose(text: str, literals: Literals, env: Environment, markers: MarkerMap | None) -> Literals | None:
    """ "use one of the rectangles" on a goal that leaves a choice among the cubes: the choice
    is among those objects instead (None unless the goal has exactly one such choice)."""
    match = _P["meant"].match(text)
    if match is None:
        return None
    used = set(goal_ids(literals))
    named = [m for m in ids_of(match.group("np"), env, markers) if m not in used]
    choices = [lit for lit in literals if len(lit.slots().get("object", [])) > 1]
    if len(named) < 2 or len(choices) != 1:
        return None
    choice = choices[0]
    if not all(same_role(choice.slots()["object"][0], m, env) for m in named):
        return None
    return [lit.model_copy(update={"object": named}) if lit is choice else lit for lit in literals]


_SAME_PLACE = re.compile(
    r",?\s+(?:in |into |to |on )?(?:the )?same (?:" + "|".join(word_tuple("goal_edits.SAME_PLACE_NOUNS")) + r")$"
)


_AFTERWARDS = _P["afterwards_tail"]
_PLACED = _P["placed_passive"]
_AND_SAME = _P["and_same"]


def too(text: str, literals: Literals, env: Environment, markers: MarkerMap | None) -> Literals | None:
    """ "the yellow rectangle too": the last literal that moves something, for that object as
    well ("also the green rectangle, same case"); "put the blue cube there too": "there" is where
    the goal's one placed object goes."""
    if re.match(r"^(?:and\s+)?also\b", text):
        text = _PLACED.sub("", _AFTERWARDS.sub("", text))  # "also X is placed in the same case afterwards"
        text = _SAME_PLACE.sub(" too", text)
    text = _AND_SAME.sub(r"\1 too", text)  # "and the other one, same": an addition
    match = _P["too"].match(text)
    if match is None:
        return None
    if re.search(r"\bthere\b", match.group("np")):
        places = [lit for lit in literals if isinstance(lit, Inside | OnTop)]
        if len(places) != 1:
            return None
        place = places[0]
        where = place.container if isinstance(place, Inside) else place.support
        if len(where) != 1:
            return None
        prep = "in" if isinstance(place, Inside) else "on"
        said = read_instruction(
            re.sub(r"\bthere\b", f"{prep} {describe_id(where[0], env)}", match.group("np")), env, markers
        )
        new_lits = [lit for lit in said.goal.literals if lit not in literals]
        return terminal_last(literals + new_lits) if new_lits and not said.questions else None
    new = again_for(text, literals, env, markers)
    if new is None:
        return None
    return terminal_last(literals + [lit for lit in new if lit not in literals])


def again_for(text: str, literals: Literals, env: Environment, markers: MarkerMap | None) -> Literals | None:
    """The literals of *literals* about one object, for the object *text* names ("the blue
    cube too", "the other one", "do the same with the red one")."""
    match = _P["too"].match(text)
    phrase = match.group("np") if match else text
    same = _P["same"].match(phrase) or (_P["now"].match(phrase) if match is None else None)
    phrase = same.group("np") if same else phrase
    if match is None and same is None and not re.match(r"^(?:and\s+)?(?:the\s+)?other\b", phrase):
        return None
    subjects = [m for lit in literals for m in lit.subject()]
    subjects = list(dict.fromkeys(subjects))
    if len(subjects) != 1:
        return None
    old = subjects[0]
    phrase = re.sub(r"^and\s+", "", phrase)
    if re.fullmatch(r"(?:the )?other(?: one)?|(?:the )?other [a-z_]+", phrase):
        spare = alternatives([old], env, [])
        if len(spare) != 1:
            return None
        new = spare[0]
    else:  # "the blue one": of the objects it may name, the one that can take the old one's part
        found = [m for m in ids_of(phrase, env, markers) if m != old and same_role(old, m, env)]
        if len(found) != 1:
            return None
        new = found[0]
    about = [lit for lit in literals if old in lit.subject()]
    return replace_id(about, old, new)

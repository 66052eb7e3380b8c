"""Requests in any form, restated as commands: what the clause wants, not which words it uses.

People ask for the same thing in many shapes: a command ("drop the cube in the box"), a
hedged or polite one ("could you maybe pop the cube into the box?"), a wish ("I'd like
the cube to end up in the box", "I want the blue block on the red one"), an end state
("the cube should be inside the box", "the cube belongs in the box", "the red one goes
on the yellow one", "let the cube take the box's place"), a passive ("the cube is to be
pushed to ...") or a bare description ("red cube in the blue case", "blue cube -> red
case", "the red block for me"). :func:`restate` finds the parts of a clause -- the
request frame, the subject noun phrases, the verb or state word and the relation -- and
returns the clause as a verb-first command that :mod:`clauses` reads. A clause that asks
nothing keeps its words.
"""

from __future__ import annotations

from leracs.planning.symbolic import lexicon
from leracs.planning.symbolic.clauses import keeps_in_place
from leracs.planning.symbolic.counts import fraction_at
from leracs.planning.symbolic.lexicon import (
    COLOUR_WORDS,
    IMPOSSIBLE_VERBS,
    KIND_WORDS,
    NEGATIONS,
    VERBS,
    WORDS,
    Token,
)
from leracs.planning.symbolic.phrases import parse_np

_ITEM_KINDS = {None, "thing", "cube", "rectangle", "dummy_fuse"}


#: Frames of a remark about how things are now ("you know how X is ...", "as you can see X is ...").
_REMARK_FRAMES: tuple[tuple[str, ...], ...] = lexicon.phrase_tuple("requests._REMARK_FRAMES")


def _tok(text: str) -> Token:
    return Token(text, False, text)


def _is_verb(tokens: list[Token], i: int) -> bool:
    w = tokens[i].text
    if w not in VERBS and w not in IMPOSSIBLE_VERBS:
        return False
    before = tokens[i - 1].text if i > 0 else ""
    after = tokens[i + 1].text if i + 1 < len(tokens) else ""
    if w in WORDS["requests._VERB_NOUNS"] and (
        before in WORDS["requests._DETERMINERS"] or (before.endswith("s") and before in KIND_WORDS)
    ):
        return False  # "the place of", "in my hand", "a stack"
    if w in ("hand", "hands") and before in ("my", "your", "the", "in"):
        return False
    said_of = before.rstrip("s") in KIND_WORDS and after in ("", "and", ",", "then", "with")
    if w == "open" and (before in ("be", "is", "are", "stay", "remain", "all", "both") or said_of):
        return False  # "should be open", "both holders open and ...": a state, read below
    if w in ("set", "place", "position", "spot") and after in ("of",):
        return False
    return not (w == "turn" and after == "on")


def _subjects(tokens: list[Token], start: int) -> tuple[list[Token], int]:
    """Noun phrases joined by "and" / "," / "or" from *start*: their tokens and the index after."""
    i = start
    np, j = parse_np(tokens, i)
    if np is None:
        return [], start
    end = j
    while end < len(tokens) and tokens[end].text in ("and", ",", "or", "as", "well"):
        k = end
        while k < len(tokens) and tokens[k].text in ("and", ",", "or", "as", "well"):
            k += 1
        more, jj = parse_np(tokens, k)
        if more is None or more.pronoun is not None:
            break
        end = jj
    return tokens[start:end], end


def _first_np(tokens: list[Token]) -> int | None:
    for i in range(len(tokens)):
        if tokens[i].text in ("it", "them", "they") and all(
            t.text in WORDS["requests._FRAME"] or t.text in WORDS["requests._MODALS"] for t in tokens[:i]
        ):
            return i
        if _is_verb(tokens, i):
            continue
        np, _ = parse_np(tokens, i)
        if np is not None and np.pronoun is None:
            return i
    return None


def _relation(rest: list[Token]) -> tuple[str | None, list[Token]]:
    """What a state part asks for ("in the box" -> put, "handed to me" -> give ...), and
    the words that carry on after the verb that is made."""
    i = 0
    texts = [t.text for t in rest]
    n = len(texts)
    while i < n and (texts[i] in WORDS["requests._STATES"] or texts[i] in WORDS["requests._MODALS"]):
        if texts[i] == "to" and i + 1 < n and not (
            texts[i + 1] in WORDS["requests._STATES"]
            or texts[i + 1] in WORDS["requests._MODALS"]
            or texts[i + 1] in VERBS
        ):
            break  # "to the red case": a relation, not "to be"
        if texts[i] == "over" and i + 1 < n and texts[i + 1] in ("there", "here") and i + 2 >= n:
            i += 1
            continue
        if texts[i] == "there" and i + 1 >= n:
            # "X should end up there": where the object just named is
            return "push", [_tok("to"), _tok("where"), _tok("it"), _tok("is")]
        i += 1
    tail = rest[i:]
    w = texts[i] if i < n else ""
    nxt = texts[i + 1] if i + 1 < n else ""
    if w in ("hand", "handed", "give", "given", "deliver", "delivered", "pass", "passed") or (
        w in WORDS["requests._INTO"] | {"to", "with"}
        and nxt in ("my", "me", "your", "user", "the")
        and "hand" in texts[i:i + 4]
    ):
        return "give", []
    if w == "to" and nxt in ("me", "us", "the") and (nxt != "the" or "user" in texts[i:i + 3]):
        return "give", []
    if w == "for" and nxt in ("me", "us"):
        return "give", []
    if w == "open" or w == "opened" or (w == "pulled" and nxt == "out"):
        return "open", []
    if w in WORDS["requests._INTO"] and (WORDS["requests._GRIPPER"] & set(texts[i:i + 4])):
        return "hold", []
    if w in WORDS["requests._INTO"] and WORDS["requests._TOWER_WORDS"] & set(texts[i + 1:i + 3]):
        return "stack", [
            t for t in tail[1:] if t.text not in WORDS["requests._TOWER_WORDS"] and t.text not in ("a", "the", "one")
        ]
    if w in ("form", "forming", "make", "a", "as") and WORDS["requests._TOWER_WORDS"] & set(texts[i:]):
        after = [t for t in tail if t.text not in ("form", "forming", "make", "as")]
        return "stack", after
    if w == "stack" or (w in WORDS["requests._ONTO"] and texts[i + 1:i + 3] == ["each", "other"]) or (
        texts[i:i + 4] == ["on", "top", "of", "each"]
    ):
        return "stack", [t for t in tail[1:] if t.text not in ("each", "other", "on", "top", "of")]
    if fraction_at(rest, i)[0] is not None:
        return "push", tail  # "4 halfway to 0": part of the way there
    if w in ("take", "taking") and ("place" in texts[i:i + 6] or "spot" in texts[i:i + 6] or "position" in texts[i:]):
        return "push", [_tok("to"), *tail[1:]]
    if w in WORDS["requests._INTO"] | WORDS["requests._ONTO"] | {
        "to", "where", "at", "next", "beside", "behind", "near", "in", "towards", "per"
    } | WORDS["destinations._NEAR_WORDS"] or (
        w == "on" and nxt == "top"
    ):
        if w == "in" and nxt == "place":
            return "push", tail
        if w in ("where", "at") or (w == "to" and nxt in ("where", "the") and "position" in texts[i:i + 4]):
            return "push", tail
        return "put", tail
    if w in VERBS:
        return VERBS[w], tail[1:]
    return None, tail


def user_is_holder_of(frame: list[Token], names: list[Token], rest: list[Token]) -> bool:
    """ "X ends up with me", "I end up with X", "I get one of the rectangles": the user has it."""
    texts = [t.text for t in rest]
    return bool(names) and names[0].text not in ("i", "we") and texts[-2:] in (["with", "me"], ["with", "us"])


def _names_something(tokens: list[Token]) -> bool:
    """Whether *tokens* hold a noun phrase with content or a pronoun ("it", "them")."""
    return any(t.text in ("it", "them", "they", "everything", "all") for t in tokens) or any(
        (np := parse_np(tokens, i)[0]) is not None and (np.described or np.marker is not None or np.quantifier)
        for i in range(len(tokens))
    )


def _skip_modifier(tokens: list[Token], after: int) -> int:
    """Past "with the colours of the cases" / "that are red" after a subject, up to the modal
    or state word that carries on the sentence (or *after* when there is none)."""
    if after >= len(tokens) or tokens[after].text not in WORDS["requests._MODIFIER_START"]:
        return after
    for k in range(after + 1, min(len(tokens), after + 9)):
        w = tokens[k].text
        if w in ("should", "must", "need", "needs", "has", "have", "is", "are", "will", "belong", "go", "end"):
            return k
        if w in VERBS and _is_verb(tokens, k):
            return after
    return after


#: People other than the user and the robot, as the subject of a verb ("he can take it home").
_OTHER_PEOPLE: frozenset[str] = lexicon.word_set("requests.OTHER_PEOPLE")


def restate(tokens: list[Token]) -> list[Token]:
    """The clause as a verb-first command (its own words when it asks nothing)."""
    if not tokens or tokens[0].text in NEGATIONS:
        return tokens
    texts = [t.text for t in tokens]
    if {"not", "never", "dont"} & set(texts[:4]):
        return tokens
    if texts[0] in ("get", "make") and texts[-1] == "ready" and len(texts) > 2:
        return [_tok("prepare"), *tokens[1:-1]]  # "get both fuse holders ready": prepare them
    if any(tuple(texts[: len(frame)]) == frame for frame in _REMARK_FRAMES):
        return tokens  # "you know how the red cube is sitting on the table": a remark, not a wish
    if keeps_in_place(texts):
        return tokens  # "the rectangles can stay where they are": a constraint
    verb = next((i for i in range(len(tokens)) if _is_verb(tokens, i)), None)
    subject = _first_np(tokens)
    frame = tokens[: min(x for x in (verb, subject, len(tokens)) if x is not None)]
    if any(t.text in KIND_WORDS or t.text in COLOUR_WORDS or t.marker is not None for t in frame):
        return tokens  # something before the request that we do not read: leave it to the clause reader
    if verb is not None and _OTHER_PEOPLE & {t.text for t in tokens[:verb]}:
        return tokens  # "then he can take it home": what someone else does, a remark
    user_is_holder = any(t.text in ("i", "me", "we") for t in tokens[: verb if verb is not None else 0])
    if verb is not None and (
        subject is None
        or verb < subject
        or all(t.text in WORDS["requests._FRAME"] or t.text in WORDS["requests._MODALS"] for t in tokens[:verb])
    ):
        if user_is_holder and tokens[verb].text in ("hold", "get", "have"):
            return [_tok("give"), _tok("me"), *tokens[verb + 1:]]  # "I should end up holding X"
        if verb > 0 and not _names_something(tokens[verb + 1:]):
            return tokens  # "let's see if you can get this right": no object, a remark
        return tokens[verb:]
    if subject is None:
        if tokens[0].text in WORDS["requests._STATES"] and tokens[0].text not in (
            "be", "is", "are", "there", "right", "back"
        ):
            action, tail = _relation(tokens)
            if action in ("put", "push", "stack"):
                return [_tok(action), _tok("it"), *tail]  # "... going into the blue case"
        return tokens
    wants = bool(WORDS["requests._WANT"] & {t.text for t in frame})
    names, after = _subjects(tokens, subject)
    if tokens[subject].text in ("it", "them", "they"):
        names, after = tokens[subject:subject + 1], subject + 1
    head, _ = parse_np(tokens, subject)
    after = _skip_modifier(tokens, after)
    rest = tokens[after:]
    if verb is not None and verb >= after and all(
        t.text in WORDS["requests._MODALS"] or t.text in WORDS["requests._STATES"] for t in tokens[after:verb]
    ):
        word = tokens[verb].text
        later = [t.text for t in tokens[verb + 1:verb + 6]]
        if word == "take" and {"place", "spot", "position", "location"} & set(later):
            return [_tok("push"), *names, _tok("to"), *tokens[verb + 1:]]  # "X should take Y's place"
        if word in ("hold", "contain", "have", "take", "get") and (
            head is not None and head.kind in WORDS["requests._CONTAINER_KINDS"]
        ):
            return [_tok("put"), *tokens[verb + 1:], _tok("into"), *names]  # "the blue case should hold both bars"
        if word in ("hold", "have", "get") and user_is_holder:
            return [_tok("give"), _tok("me"), *tokens[verb + 1:]]
        # "the cube is to be pushed to ...", "the cubes should be stacked", "X must be sorted by colour"
        return [tokens[verb], *names, *tokens[verb + 1:]]
    if verb is not None and verb < subject and user_is_holder and tokens[verb].text in ("hold", "get"):
        return [_tok("give"), _tok("me"), *tokens[verb + 1:]]
    texts_rest = [t.text for t in rest]
    k = 0
    while k < len(rest) and (
        texts_rest[k] in WORDS["requests._MODALS"] or texts_rest[k] in ("to",)
    ) and texts_rest[k] not in (
        "have", "has", "get"
    ):
        k += 1
    owner_word = texts_rest[k] if k < len(rest) else ""
    if (
        head is not None
        and head.kind in WORDS["requests._CONTAINER_KINDS"]
        and owner_word in WORDS["requests._CONTAIN"]
    ):
        return [_tok("put"), *rest[k + 1:], _tok("into"), *names]  # "the red case should contain both blocks"
    owns = owner_word in ("have", "has", "get", "carry", "carries", "hold")
    if head is not None and owns and "top" in texts_rest and parse_np(rest, k + 1)[0] is not None:
        cut = [t for t in rest[k + 1:] if t.text not in ("on", "top", "of", "it", "them")]
        return [_tok("put"), *cut, _tok("on"), *names]  # "the yellow rectangle has the red cube on top"
    if user_is_holder_of(frame, names, rest):
        return [_tok("give"), _tok("me"), *(names if names and names[0].text not in ("i", "we") else rest[k + 1:])]
    action, tail = _relation(rest)
    is_item = head is not None and (head.pronoun is not None or head.kind in _ITEM_KINDS)
    if action is None:
        second, end = parse_np(rest, 0) if rest else (None, 0)
        if (
            second is not None
            and second.kind in WORDS["requests._CONTAINER_KINDS"]
            and is_item
            and end >= len(rest) - 1
        ):
            return [_tok("put"), *names, _tok("into"), *rest]  # "blue cube red case"
        if not is_item:
            return tokens
        user_gets = any(t.text in ("i", "we") for t in frame) and any(t.text in ("with", "receive") for t in frame)
        if (wants or user_gets or any(t.text in ("please", "me") for t in [*frame, *rest])) and all(
            t.text in WORDS["requests._FRAME"]
            or t.text in WORDS["requests._MODALS"]
            or t.text in ("me", "please", "for", "now", "thanks")
            for t in rest
        ):
            return [_tok("give"), _tok("me"), *names]  # "I want the red block", "one rectangle please"
        return tokens
    if action == "give" or (action == "hold" and user_is_holder):
        return [_tok("give"), _tok("me"), *names]
    if action == "hold":
        return [_tok("pick"), *names]
    if action == "open":
        return [_tok("open"), *names]
    return [_tok(action), *names, *tail]

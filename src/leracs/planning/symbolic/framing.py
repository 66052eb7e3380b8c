"""Sentence shapes that hide the request: purpose clauses, clefts, destinations first,
hedges, asides and telegraphic fragments.

These run on the tokens of one sentence (or on the sentences of an instruction) before
the clause reader, and give it the plain shape it reads:

- a purpose clause carries the goal: "move the cube so that it ends up in the box",
  "rearrange things so the cube sits in the box", "shift the cube in order to put it
  where ..." -- the words before the purpose name the objects ("it" refers to them);
- clefts put the object last: "what I want in the blue case is the red cube", "the red
  case is where I want the blue cube";
- the destination can come first: "into the blue case with the red cube";
- hedges and manner adverbs change nothing: "I think maybe the cube should probably go";
- asides between commas say nothing about the goal: "the red block, the one my kid
  likes, belongs in ...", "push, not carry, the cube ...", "..., doesn't matter which, ...";
- fragments in separate sentences belong together: "red cube. blue case.", "block. me.".

:func:`indifferent` tells whether the instruction says any one will do ("whichever",
"doesn't matter which", "one of the cases"): then "the block" with two blocks on the
table is read as either of them instead of asking which.
"""

from __future__ import annotations

import re

from leracs.planning.symbolic import lexicon
from leracs.planning.symbolic.lexicon import CORRECTION_WORDS, KIND_WORDS, VERBS, Token, is_adverb
from leracs.planning.symbolic.manners import only_holding, touching, without_times
from leracs.planning.symbolic.ordering import in_order
from leracs.planning.symbolic.phrases import find_np, parse_np
from leracs.planning.symbolic.refining import place_said_again
from leracs.planning.symbolic.relatives import free_relatives

#: Hedge words that change nothing about what is asked.
HEDGES: frozenset[str] = lexicon.word_set("framing.HEDGES")
#: Words that start a purpose clause (after "so"/"such" they need a subject).
_PURPOSE: tuple[tuple[str, ...], ...] = lexicon.phrase_tuple("framing._PURPOSE")
_CLEFT_WANT: frozenset[str] = lexicon.word_set("framing._CLEFT_WANT")
_BE: frozenset[str] = lexicon.word_set("framing._BE")
_INTO: frozenset[str] = lexicon.word_set("framing._INTO")
_LEAD: frozenset[str] = lexicon.word_set("framing._LEAD")
#: Words that say any one will do.
_INDIFFERENT = re.compile(
    r"\b(?:whichever|whatever|either|any|no matter which|does not matter which|do not care which"
    r"|not matter which|one of the|one or the other|any of|you choose|your choice|up to you)\b"
)
#: Parts between commas that start like an aside about an object or the speaker.
_ASIDE_STARTS: tuple[tuple[str, ...], ...] = lexicon.phrase_tuple("framing._ASIDE_STARTS")
#: Fragments that are a whole sentence but only add to the one next to them.
_FRAGMENT_WORDS: frozenset[str] = lexicon.word_set("framing._FRAGMENT_WORDS")


def reframed(tokens: list[Token]) -> list[Token]:
    """One sentence in the plain shape: no hedges, no frame, no cleft, steps in order."""
    plain = free_relatives(without_times(_with_said_as_and(tokens)))
    return in_order(unclefted(without_frame(drop_hedges(only_holding(touching(plain))))))


_PLACED_IN = lexicon.WORDS["requests._ONTO"] | {w for w in lexicon.WORDS["requests._INTO"] if w != "with"}


def _with_said_as_and(tokens: list[Token]) -> list[Token]:
    """ "the middle holder open with the fuse inside it" -> "... open and the fuse inside it":
    an end state said with "with" and a place that points back at the object before it."""
    texts = [t.text for t in tokens]
    for k in range(1, len(texts) - 3):
        if texts[k] != "with":
            continue
        np, end = parse_np(tokens, k + 1)
        if np is None or np.pronoun is not None or end >= len(texts) or texts[end] not in _PLACED_IN:
            continue
        rest = texts[end : end + 5]
        if "it" in rest or "them" in rest:
            return [*tokens[:k], Token("and", False, "and"), *tokens[k + 1 :]]
    return tokens


def indifferent(text: str) -> bool:
    """Whether the (normalised) instruction says that any one of several will do."""
    return _INDIFFERENT.search(text) is not None


def drop_hedges(tokens: list[Token]) -> list[Token]:
    """Without hedges and manner adverbs ("maybe", "probably", "carefully"), and without
    "sort of" / "kind of" before a verb ("I'd sort of like")."""
    out: list[Token] = []
    k = 0
    while k < len(tokens):
        tok = tokens[k]
        nxt = tokens[k + 1].text if k + 1 < len(tokens) else ""
        after = tokens[k + 2].text if k + 2 < len(tokens) else ""
        before = out[-1].text if out else ""
        if tok.text in ("sort", "kind") and nxt == "of" and before not in ("the", "a", "this", "that", "what") and (
            after not in KIND_WORDS and after not in ("the", "a")
        ):
            k += 2
            continue
        corrects = before in ("or", "but") and tok.text in CORRECTION_WORDS  # "..., or actually the red one"
        if (tok.text in HEDGES or (is_adverb(tok.text) and tok.text not in VERBS)) and not corrects:
            k += 1
            continue
        out.append(tok)
        k += 1
    return out or tokens


def _starts(texts: list[str], phrases: tuple[tuple[str, ...], ...]) -> int:
    for phrase in phrases:
        if tuple(texts[: len(phrase)]) == phrase:
            return len(phrase)
    return 0


def purpose_split(tokens: list[Token]) -> tuple[list[Token], list[Token]] | None:
    """(the words before a purpose clause, the purpose clause), or None when there is none.
    "so" alone counts when a noun phrase or pronoun follows it and something came before."""
    texts = [t.text for t in tokens]
    for k in range(1, len(tokens) - 1):
        size = _starts(texts[k:], _PURPOSE)
        if size and k + size < len(tokens):
            return tokens[:k], tokens[k + size:]
        if texts[k] == "by" and texts[k + 1] in VERBS and k >= 2 and find_np(tokens, k + 2)[0] is not None:
            return tokens[:k], tokens[k + 1:]  # "clear the table by putting the cubes in the cases"
        if texts[k] == "," and k >= 2 and _elaborates(texts[k + 1:]):
            return tokens[:k], tokens[k + 1:]  # "sort the cubes by colour, each into the case of its own colour"
        if texts[k] == "so" and texts[k - 1] not in (",", "and", "right", "ok", "okay", "well") and k >= 2:
            np, _ = parse_np(tokens, k + 1)
            if np is not None and texts[k + 1] not in ("much",):
                return tokens[:k], tokens[k + 1:]
    return None


def _elaborates(texts: list[str]) -> bool:
    """Whether the words after a comma restate where each object of the words before goes
    ("each into its own case", "each one in the case of its colour")."""
    lead = 2 if texts[:2] in (["each", "one"], ["every", "one"]) else 1 if texts[:1] == ["each"] else 0
    return bool(lead) and texts[lead:lead + 1] in (["into"], ["in"], ["to"], ["onto"], ["on"], ["inside"])


def with_antecedent(purpose: list[Token], before: list[Token]) -> list[Token]:
    """The purpose clause with a leading "each one" / "each" / "they" replaced by the noun
    phrase of the words before it ("sort the cubes so each one is in its own case")."""
    texts = [t.text for t in purpose]
    lead = 2 if texts[:2] in (["each", "one"], ["every", "one"]) else 1 if texts[:1] in (["each"], ["they"]) else 0
    if not lead:
        return purpose
    for i in range(len(before)):
        np, end = parse_np(before, i)
        if np is None or np.pronoun is not None:
            continue
        joined = _joined_end(before, end)
        if np.plural or joined > end:  # "the cubes", "the red cube and the blue cube"
            return [*before[i:joined], *purpose[lead:]]
    return purpose


def _joined_end(tokens: list[Token], end: int) -> int:
    """The index after the noun phrases joined by "and" / "," to the one ending at *end*."""
    while end + 1 < len(tokens) and tokens[end].text in ("and", ","):
        k = end + 1 if tokens[end + 1].text != "and" else end + 2
        more, after = parse_np(tokens, k)
        if more is None or more.pronoun is not None:
            break
        end = after
    return end


def unclefted(tokens: list[Token]) -> list[Token]:
    """ "what I want in the blue case is the red cube" -> "I want the red cube in the blue
    case"; "the red case is where I want the blue cube" -> "I want the blue cube in the red
    case"; "into the blue case with the red cube" -> "put the red cube into the blue case"."""
    texts = [t.text for t in tokens]
    lead = 0
    while lead < len(texts) and texts[lead] in _LEAD:
        lead += 1
    if texts[lead:lead + 1] == ["what"] and lead:
        return [*tokens[:lead], *unclefted(tokens[lead:])]
    if texts[:1] == ["what"] and len(texts) > 3:
        be = next((k for k in range(2, len(texts)) if texts[k] in _BE), None)
        if be is not None and _CLEFT_WANT & set(texts[1:be]) and be + 1 < len(texts):
            middle = tokens[1:be]
            want = next(k for k, t in enumerate(middle) if t.text in _CLEFT_WANT)
            obj = [t for t in tokens[be + 1:] if t.text != "for"]
            return [*middle[: want + 1], *obj, *middle[want + 1:]]
    np, end = parse_np(tokens, 0)
    if np is not None and np.pronoun is None and texts[end:end + 2] in (["is", "where"], ["are", "where"]):
        rest = tokens[end + 2:]
        rest_texts = [t.text for t in rest]
        wish = next((k for k, w in enumerate(rest_texts) if w in _CLEFT_WANT), None)
        if wish is not None and np.kind in ("case", "fuse_holder"):
            return [*rest, Token("into", False, "into"), *tokens[:end]]
    if texts[:1] and texts[0] in _INTO and np is None:
        place, dest_end = parse_np(tokens, 1)
        if place is not None and texts[dest_end:dest_end + 1] == ["with"]:
            item, obj_end = parse_np(tokens, dest_end + 1)
            if item is not None:
                verb = Token("put", False, "put")
                return [verb, *tokens[dest_end + 1:obj_end], tokens[0], *tokens[1:dest_end], *tokens[obj_end:]]
    return tokens


def _restates(previous: list[Token], part: list[Token]) -> bool:
    """ "the red block, the red one": a noun phrase that only names the one before again."""
    np, end = parse_np(part, 0)
    if np is None or np.pronoun is not None or end != len(part) or part[-1].text != "one":
        return False
    for i in range(len(previous)):
        before, stop = parse_np(previous, i)
        if before is not None and stop == len(previous) and before.pronoun is None:
            return not np.colours or np.colours == before.colours
    return False


def tower_command(tokens: list[Token]) -> list[Token]:
    """A verbless sentence that starts with a tower ("a tower with the blue one on top",
    "tower: red on yellow") asks to build it."""
    np, end = parse_np(tokens, 0)
    described = {"with", "of", "top", "bottom", "on", "onto"} & {t.text for t in tokens[end:]}
    if np is not None and np.kind == "tower" and described and not any(t.text in VERBS for t in tokens):
        return [Token("build", False, "build"), *tokens]
    return tokens


_LEAD_IN: frozenset[str] = lexicon.word_set("framing._LEAD_IN")
_CAUSATIVE: frozenset[str] = lexicon.word_set("framing._CAUSATIVE")
_STATE_AFTER: frozenset[str] = lexicon.word_set("framing._STATE_AFTER")
_IT_FRAME: frozenset[str] = lexicon.word_set("framing._IT_FRAME")
#: Frames that ask for the state after them ("arrange for X to be on Y", "see to it that X is in Y").
_ARRANGE_FRAMES: tuple[tuple[str, ...], ...] = lexicon.phrase_tuple("framing._ARRANGE_FRAMES")


def without_frame(tokens: list[Token]) -> list[Token]:
    """The request inside a causative or impersonal frame: "make the red one go on the
    yellow one" -> "the red one go on the yellow one"; "it would be nice to have X on Y" ->
    "have X on Y"; "it is requested that X be placed in Y" -> "X be placed in Y"."""
    texts = [t.text for t in tokens]
    for j in range(min(len(texts) - 2, 5)):
        if texts[j:j + 2] in (["it", "if"], ["it", "when"]):
            return tokens[j + 2:]  # "I'd love it if the cube went into the box"
    if texts[:1] == ["it"] and texts[1:2] and texts[1] in _IT_FRAME:
        for j in range(2, min(len(texts), 6)):
            if texts[j] in ("to", "if", "that", "when") and j + 1 < len(texts):
                return tokens[j + 1:]
        return tokens
    k = 0
    while k < len(texts) and texts[k] in _LEAD_IN:
        k += 1
    for frame in _ARRANGE_FRAMES:
        if tuple(texts[k:k + len(frame)]) == frame and parse_np(tokens, k + len(frame))[0] is not None:
            return tokens[k + len(frame):]  # "arrange for the cube to be placed on ..."
    if k < len(texts) and texts[k] in _CAUSATIVE:
        np, end = parse_np(tokens, k + 1)
        if np is not None and np.kind != "tower" and np.pronoun is None and end < len(texts) and (
            texts[end] in _STATE_AFTER or texts[end] in VERBS
        ):
            return tokens[k + 1:]
    return tokens


def _aside(part: list[Token]) -> bool:
    texts = [t.text for t in part]
    if texts[:2] in (["i", "mean"], ["i", "meant"]) and _names_only(part[2:]):
        return False  # "..., I mean the yellow bar": a correction, read by the caller
    if texts[:2] in (["the", "one"], ["the", "ones"]) and _names_only(part):
        return True  # "the red cube, the one on the left, goes ...": it says again which one
    if _starts(texts, _ASIDE_STARTS):
        # not "please put it in the box": an aside asks for nothing
        conditional = texts[0] in ("if", "when")
        return not any(t.text in _INTO or (t.text in VERBS and not conditional) for t in part)
    # "not carry": a manner the speaker rules out, between a verb and its object
    return len(texts) <= 3 and texts[:1] == ["not"] and len(texts) > 1 and texts[1] in VERBS


#: Words a predicate starts with, when an aside cut it from its subject.
_PREDICATE_START: frozenset[str] = lexicon.word_set("framing._PREDICATE_START")


def _names_only(part: list[Token]) -> bool:
    """Whether *part* is only a noun phrase, maybe after a preposition ("the red case", "in the red case")."""
    k = 1 if part[:1] and part[0].text in _INTO else 0
    np, end = parse_np(part, k)
    return np is not None and np.pronoun is None and end == len(part)


def _corrects_next(parts: list[list[Token]], k: int) -> bool:
    """ "sorry" / "no wait" / "I mean" as a part of its own before a part that only names
    an object: the start of a correction, which the caller reads, not an aside."""
    words = {t.text for t in parts[k]}
    return words <= CORRECTION_WORDS and k + 1 < len(parts) and _names_only(parts[k + 1])


_EMPTY_PARTS = frozenset(lexicon.phrase_tuple("framing._EMPTY_PARTS"))


def _empty(part: list[Token]) -> bool:
    """ "come on", "please do one thing", "sort that out": a part that asks for nothing."""
    texts = [t.text for t in part]
    while texts and texts[0] in _LEAD_IN:
        texts = texts[1:]
    return tuple(texts) in _EMPTY_PARTS


def drop_asides(parts: list[list[Token]], steps: frozenset[int] = frozenset()) -> list[list[Token]]:
    """The comma parts without asides, and the parts an aside cut apart joined again: a
    subject and its predicate ("the red block, ..., belongs in the blue case"), a verb and
    its object ("push, not carry, the red cube ..."). The parts at *steps* (indices) follow
    "then": a new step ("open the middle holder, then the one on the right"), not a place
    said again."""
    out: list[list[Token]] = []
    cut = False
    for k, part in enumerate(parts):
        if _empty(part):
            continue
        if k > 0 and _corrects_next(parts, k):
            out.append(part)
            cut = False
            continue
        refined = place_said_again(out[-1], part) if k > 0 and out and k not in steps else None
        if refined is not None:
            out[-1], cut = refined, True  # "the second cube, the one on the right, ..."
            continue
        if cut and out and k > 1 and place_said_again(parts[k - 2], parts[k - 1]) and part[0].text in _INTO:
            out[-1], cut = [*out[-1], *part], False  # "..., the one on the right, in the first case"
            continue
        if k > 0 and k not in steps and (_aside(part) or _restates(parts[k - 1], part)) and len(parts) > 1:
            cut = True
            continue
        if cut and out:
            last = out[-1]
            first = part[0].text
            lone_verb = last[-1].text in VERBS and not any(parse_np(last, i)[0] for i in range(len(last)))
            if (_ends_in_np(last) and (first in _PREDICATE_START or first == "to")) or (
                lone_verb and parse_np(part, 0)[0] is not None
            ):
                out[-1] = [*last, *part]
                cut = False
                continue
        cut = False
        out.append(part)
    return out or [part for part in parts if not _empty(part)] or parts


def _ends_in_np(tokens: list[Token]) -> bool:
    """Whether a noun phrase (not a pronoun) runs to the end of *tokens*."""
    for i in range(len(tokens)):
        np, end = parse_np(tokens, i)
        if np is not None and np.pronoun is None and end == len(tokens):
            return True
    return False


def join_fragments(sentences: list[list[Token]]) -> list[list[Token]]:
    """Sentences that are only a noun phrase or "me" / "now" join the one before with a
    comma ("red cube. blue case." -> "red cube, blue case"; "block. me. now.")."""
    out: list[list[Token]] = []
    comma = Token(",", False, ",")
    for tokens in sentences:
        np, end = parse_np(tokens, 0)
        fragment = (np is not None and np.pronoun is None and end == len(tokens)) or all(
            t.text in _FRAGMENT_WORDS for t in tokens
        )
        previous = out[-1] if out else None
        verbless = not any(t.text in VERBS for t in tokens)
        if (fragment or verbless) and previous is not None and _fragmentary(previous):
            out[-1] = [*previous, comma, *tokens]
            continue
        out.append(tokens)
    return out


def _fragmentary(tokens: list[Token]) -> bool:
    """A run of noun phrases and fragment words with no verb ("red cube", "block, me")."""
    i = 0
    while i < len(tokens):
        if tokens[i].text in _FRAGMENT_WORDS or tokens[i].text == ",":
            i += 1
            continue
        np, end = parse_np(tokens, i)
        if np is None or np.pronoun is not None:
            return False
        i = end
    return True

"""Clauses: an instruction split at commas, "and", "then" and "but", each classified.

A clause is an action (a verb class with its objects and destination), a remark that asks
nothing of the robot (politeness, "make sure ...", "don't move the other objects"), an
action the robot cannot do (rotate, crush, point), an elliptic continuation ("... and the
blue block in the blue case"), a bare noun phrase that joins the clause before, or "vice
versa".
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum
from itertools import pairwise

from leracs.planning.symbolic import lexicon
from leracs.planning.symbolic.counts import count_at, directions_at
from leracs.planning.symbolic.destinations import PLACE_NOUNS, parse_destination
from leracs.planning.symbolic.lexicon import (
    COLOUR_WORDS,
    COUNT_WORDS,
    DIRECTION_WORDS,
    FILLER_STARTS,
    IMPOSSIBLE_NOUNS,
    IMPOSSIBLE_VERBS,
    KIND_WORDS,
    NEGATIONS,
    PREFIX_PHRASES,
    PREFIX_WORDS,
    VERBS,
    Token,
    is_adverb,
)
from leracs.planning.symbolic.phrases import Dest, Destination, exclusion, find_np, parse_np
from leracs.planning.symbolic.references import Mode, NounPhrase
from leracs.planning.symbolic.spatial import side_length


class ClauseKind(StrEnum):
    """What a clause asks of the robot, if anything."""

    ACTION = "action"  # a verb class with its objects and destination
    FILLER = "filler"  # politeness or a remark that asks nothing ("make sure ...")
    REFUSE = "refuse"  # an action the robot cannot do (rotate, crush, point)
    UNKNOWN = "unknown"  # a word the reader does not know
    ELLIPSIS = "ellipsis"  # "... and the blue block in the blue case"
    CONJUNCT = "conjunct"  # a bare noun phrase that joins the clause before
    VICE_VERSA = "vice_versa"
    SAME = "same"  # "the same with the blue one"
    CONDITION = "condition"  # "if ...": a condition the robot cannot check first


@dataclass
class Clause:
    """One clause: an action class with its objects and destination, or a non-action."""

    kind: ClauseKind
    text: str
    verb: str | None = None
    objects: list[NounPhrase] = field(default_factory=list)
    destination: Destination | None = None
    sort: bool = False
    separate: bool = False
    top: NounPhrase | None = None  # "a tower with X on top"
    message: str = ""
    towers: int | None = None  # "build two towers": how many (0: as many as the objects make)
    corrected: bool = False  # a later "I mean ..." replaced one of its phrases
    in_turn: bool = False  # its objects were named one by one after it ("the cubes, the right one first, ...")


def keeps_in_place(texts: list[str]) -> bool:
    """ "X can stay where they are", "leave the rest as it is", "X remain in place": nothing to do."""
    for k, w in enumerate(texts):
        if w == "left" and texts[k + 1 : k + 2] in (["alone"], ["untouched"]):
            return True  # "and then the whole thing left alone"
        if w in ("stay", "remain", "leave", "keep") and (
            texts[k + 1:k + 2] in (["where"], ["as"], ["put"], ["untouched"], ["still"], ["alone"])
            or texts[k + 1:k + 3] == ["in", "place"]
            or (w in ("leave", "keep") and any(x in ("where", "as", "alone", "untouched") for x in texts[k + 2:k + 6]))
        ):
            return True
    return False


# ---- clauses ---------------------------------------------------------------------------
def split_clauses(tokens: list[Token]) -> list[list[Token]]:
    """Split a sentence's tokens at commas, "and" (not between colours), "then" and "but"."""
    out: list[list[Token]] = [[]]
    for k, tok in enumerate(tokens):
        w = tok.text
        before = tokens[k - 1].text if k > 0 else ""
        after = tokens[k + 1].text if k + 1 < len(tokens) else ""
        between_colours = before in COLOUR_WORDS and after in COLOUR_WORDS
        if w == "but" and before in ("everything", "all", "anything"):
            out[-1].append(tok)  # "everything but the yellow rectangle": an exception, not a new clause
            continue
        if _runs_on(tokens, k, out[-1]) or _next_command(tokens, k, out[-1]):
            out.append([])  # "red cube in red case blue cube in blue case": a new part without a comma
        if w == "," and side_length([t.text for t in tokens[k + 1 : k + 7]]):
            out[-1].append(tok)  # "next to 0, right side": the side of the place, not a new clause
            continue
        if w == "then" and before in ("is", "are", "should", "must", "will", "can", "would", "could", "gets"):
            continue  # "the fuse is then to be inserted": one clause, said in order
        if w == "and" and _between_open(out[-1]):
            out[-1].append(tok)  # "the block between the red cube and the green rectangle"
            continue
        if w == "," or w in ("then", "but") or (w == "and" and not between_colours):
            if w == "then" and out[-1] and out[-1][-1].text in ("and",):
                out[-1].pop()
            if out[-1]:
                out.append([])
            continue
        out[-1].append(tok)
    return [c for c in out if c]


def _between_open(current: list[Token]) -> bool:
    """Whether *current* ends in "between" and one noun phrase, so an "and" names the other."""
    texts = [t.text for t in current]
    if "between" not in texts:
        return False
    k = len(texts) - 1 - texts[::-1].index("between")
    np, end = parse_np(current, k + 1)
    return np is not None and np.pronoun is None and end == len(current)


def steps_of(tokens: list[Token], parts: list[list[Token]]) -> frozenset[int]:
    """The indices of the *parts* of *tokens* (by :func:`split_clauses`) said after "then"."""
    before = {id(b): a.text for a, b in pairwise(tokens)}
    return frozenset(k for k, part in enumerate(parts) if part and before.get(id(part[0])) == "then")


_CAUSATIVE = lexicon.word_set("framing._CAUSATIVE")


def _next_command(tokens: list[Token], k: int, current: list[Token]) -> bool:
    """Whether a verb at *k*, right after the object of a command that has no "and" before
    it, starts a command of its own ("open the middle holder put the fuse in it")."""
    if not current or tokens[k].text not in VERBS or current[0].text not in VERBS or current[0].text in _CAUSATIVE:
        return False
    before = tokens[k - 1]
    ends_object = before.text in KIND_WORDS or before.marker is not None or before.text in ("it", "them")
    said_to = k + 1 < len(tokens) and (tokens[k + 1].text == "me" or parse_np(tokens, k + 1)[0] is not None)
    return ends_object and said_to  # "... holder put the fuse in it", not "... #3 position via push"


def _runs_on(tokens: list[Token], k: int, current: list[Token]) -> bool:
    """Whether a colour and kind at *k*, right after a kind word that ends a placing part,
    start a new part of the same shape ("... in red case blue cube in blue case")."""
    texts = [t.text for t in tokens]
    placing = ("in", "into", "inside", "on", "onto")
    bare = k > 1 and texts[k - 1] in COLOUR_WORDS and texts[k - 2] in placing  # "red in red blue in blue"
    nxt = texts[k + 1] if k + 1 < len(texts) else ""
    if k > 0 and texts[k - 1] in _ENDING and texts[k] in COLOUR_WORDS and nxt in placing:
        return bool(current)  # "sort the cubes by colour please red in red ...": the parts start after "please"
    return (
        k > 0
        and (texts[k - 1] in KIND_WORDS or bare)
        and texts[k] in COLOUR_WORDS
        and texts[k + 1 : k + 2] != [] and (texts[k + 1] in KIND_WORDS or (bare and texts[k + 1] in placing))
        and any(t.text in placing for t in current)
        and any(w in placing for w in texts[k + 1 :])
    )


def _strip_prefix(tokens: list[Token]) -> list[Token]:
    words = list(tokens)
    changed = True
    while words and changed:
        changed = False
        texts = [t.text for t in words]
        for phrase in PREFIX_PHRASES:
            if tuple(texts[: len(phrase)]) == phrase:
                words = words[len(phrase) :]
                changed = True
                break
        if changed:
            continue
        if (
            words
            and words[0].text in PREFIX_WORDS
            and not (words[0].text in ("first",) and len(words) > 1 and words[1].text in KIND_WORDS)
        ):
            # "can you", "please", "now": but keep "first" in "the first cube"
            words = words[1:]
            changed = True
    return words


def classify(tokens: list[Token], text: str) -> Clause:
    """What one clause is: an action (verb class and arguments) or not."""
    words = _strip_prefix(tokens)
    if not words:
        return Clause(ClauseKind.FILLER, text)
    w = words[0].text
    nxt = words[1].text if len(words) > 1 else ""
    if w in NEGATIONS or (w in ("do", "does", "did") and nxt == "not"):
        return Clause(ClauseKind.FILLER, text, message="constraint")
    if w == "make" and nxt == "sure":
        return Clause(ClauseKind.FILLER, text)
    if keeps_in_place([t.text for t in words]):
        return Clause(ClauseKind.FILLER, text, message="constraint")  # "the rectangles can stay where they are"
    if w == "vice" and nxt == "versa":
        return Clause(ClauseKind.VICE_VERSA, text)
    if (w in ("as", "the") and "vice" in [t.text for t in words]) or w == "viceversa":
        return Clause(ClauseKind.VICE_VERSA, text)
    if w in IMPOSSIBLE_VERBS and not (w == "turn" and nxt == "on"):
        return Clause(ClauseKind.REFUSE, text, message=IMPOSSIBLE_VERBS[w])
    impossible = next((t.text for t in words if t.text in IMPOSSIBLE_NOUNS), None)
    if impossible is not None:
        return Clause(ClauseKind.REFUSE, text, message=IMPOSSIBLE_NOUNS[impossible])
    if w in VERBS:
        return _action(VERBS[w], words, text)
    if w in _REASONS:  # "because I need the blue block for my demo": a remark, unless it asks for an action too
        acts = any(t.text in VERBS for t in words[1:])
        return Clause(ClauseKind.UNKNOWN if acts else ClauseKind.FILLER, text, message=w)
    if tuple(t.text for t in words) in _ONE_EACH:  # "..., one in each": one object per container
        return Clause(ClauseKind.ELLIPSIS, text, objects=[NounPhrase(text="one", pronoun="one")], separate=True)
    if w in FILLER_STARTS or (w == "where" and nxt == "there"):
        return Clause(ClauseKind.FILLER, text)  # "..., where there's a bit of room": a remark
    np, _ = parse_np(words, 0)
    if (np is not None and np.pronoun is None) or words[0].marker is not None:
        dest, sort, separate, _ = parse_destination(words, _np_end(words))
        objects = [np] if np is not None else []
        if dest is not None or sort or separate:
            return Clause(ClauseKind.ELLIPSIS, text, objects=objects, destination=dest, sort=sort, separate=separate)
        return Clause(ClauseKind.CONJUNCT, text, objects=objects)
    if w in ("in", "into", "inside", "on", "onto") and len(words) > 1:
        dest, sort, separate, _ = parse_destination(words, 0)
        if dest is not None and dest.np is not None:
            return Clause(
                ClauseKind.ELLIPSIS, text, destination=dest, sort=sort, separate=separate
            )  # "..., in the blue case"
    if w in DIRECTION_WORDS or count_at(words, 0)[0] is not None:
        directions, _ = directions_at(words, 0)
        if directions:
            return Clause(ClauseKind.ELLIPSIS, text, destination=Destination(Dest.DIRECTIONS, directions=directions))
    mentions = find_np(words, 0)[0]
    if mentions is not None and mentions.kind not in (None, "thing", "table", "tower"):
        return Clause(ClauseKind.UNKNOWN, text, message=w)
    return Clause(ClauseKind.FILLER, text)


def _np_end(words: list[Token]) -> int:
    _, end = parse_np(words, 0)
    return end


def _action(verb: str, words: list[Token], text: str) -> Clause:
    i = 1
    n = len(words)
    nxt = words[1].text if n > 1 else ""
    if verb == "pick" and words[0].text == "get" and nxt == "me":
        verb = "give"
    if nxt in ("up", "out", "over") and (verb in ("pick", "give", "open", "take") or words[0].text == "tidy"):
        i += 1
    said = [t.text for t in words]
    if verb == "pick" and said[:2] != ["hold", "on"] and any(
        said[k : k + 2] in (["for", "me"], ["to", "me"], ["for", "us"]) and not NEGATIONS & set(said[max(0, k - 4) : k])
        for k in range(len(words))
    ):
        verb = "give"  # "get one of the cubes for me", not "hold on to it for me" or "don't give it to me"
    if verb == "put" and nxt in ("in", "inside"):
        np, end = parse_np(words, 2)
        if np is not None and np.kind not in ("case", "fuse_holder") and end == n:
            words = [words[0], *words[2:], words[1]]  # "put in the fuse": "put the fuse in"
            nxt = words[1].text
    if nxt == "open" and verb != "open":
        verb, i = "open", 2  # "pop open both drawers", "swing open the holder"
    if verb == "put" and nxt == "down":
        verb, i = "put_down", i + 1
    if verb == "give":
        words, pushed = _push_noun(words)  # "give the cube a push forward", "give it two nudges"
        if pushed:
            verb, n = "push", len(words)
    if verb in ("give", "build") or words[0].text in ("get", "pass", "bring", "hand"):
        while i < n and words[i].text in ("me", "us", "you", "the user"):
            i += 1
    texts = [t.text for t in words]
    if verb == "swap":
        words = [t for t in words if t.text not in ("around", "round", "over", "about")]
        texts = [t.text for t in words]
        n = len(words)
    if verb == "swap" and texts[i : i + 1] in (["the"], ["their"]) and set(texts[i + 1 : i + 2]) & PLACE_NOUNS:
        i += 2
        if i < n and words[i].text == "of":
            i += 1
    if verb == "build" and words[0].text == "make" and not {t.text for t in words} & _TOWER_WORDS:
        dest, _, _, _ = parse_destination(words, parse_np(words, 1)[1])
        if dest is not None and dest.kind in (Dest.INSIDE, Dest.ON):
            verb = "put"  # "Make the red cube in the red case" (German English "mach"): put it there
    if verb == "build":
        return _build(words, text)
    np, j = parse_np(words, i)
    if np is None:
        np, j = find_np(words, i, min(n, i + 4))
    while j < n:
        if is_adverb(texts[j]) or texts[j] in ("up", "out"):
            j += 1
        elif texts[j : j + 3] == ["all", "the", "way"]:
            j += 3
        else:
            break
    if texts[j : j + 3] in (["on", "each", "other"], ["onto", "each", "other"], ["on", "one", "another"]) or texts[
        j : j + 5
    ] == ["on", "top", "of", "each", "other"]:
        verb, j = "stack", n  # "put the cubes on top of each other"
    dest, sort, separate, end = parse_destination(words, j)
    if np is not None and np.pronoun is None and (np.plural or np.quantifier is Mode.ALL):
        exclusion(words, end, np)  # "put all the cubes in the blue case except the red one"
    if dest is not None and dest.np is not None and np is not None and _bare_other(dest.np):
        dest.np.kind = np.kind  # "put one cube on top of the other": the other cube
    if (
        dest is None
        and verb in ("put", "move")
        and np is not None
        and np.kind in ("case", "fuse_holder")
        and (np.pronoun is None and not np.plural)
    ):
        # "pick(3), place(1)": put what is held into the container named
        dest, np = Destination(Dest.INSIDE, np), NounPhrase(text="it", pronoun="it")
    tidy = words[0].text == "tidy" and (dest is None or dest.kind is Dest.INSIDE)
    if (verb == "empty" and np is not None and np.kind == "table") or (tidy and (np is None or np.kind == "table")):
        # "empty the table", "clear the table (into the red case)", "tidy up": everything into a case
        verb, np = "put", NounPhrase(text="everything", quantifier=Mode.ALL, kind="thing", plural=True)
    if np is not None and (tidy or (verb == "put" and words[0].text in ("empty", "clear"))):
        dest = dest or Destination(Dest.INSIDE, NounPhrase(text="the cases", kind="case", plural=True))
    objects = [np] if np is not None else []
    top = None
    towers = None
    if verb == "stack" and dest is not None and dest.np is not None and dest.np.kind == "tower":
        # "stack the blocks into two towers"
        towers, dest = _count_of(dest.np.text.split(), dest.np.plural), None
    if verb == "stack" and dest is None:
        # "stack the blocks" / "stack them with the blue one on top"
        top = _on_top_phrase(words, j)
    return Clause(
        ClauseKind.ACTION, text, verb=verb, objects=objects, destination=dest, sort=sort, separate=separate,
        top=top, towers=towers,
    )  # fmt: skip


def _bare_other(np: NounPhrase) -> bool:
    return np.other and np.kind == "thing" and not np.colours and np.marker is None and np.text == "the other"


_PUSH_NOUNS: frozenset[str] = lexicon.word_set("clauses._PUSH_NOUNS")
_TOWER_WORDS: frozenset[str] = lexicon.word_set("towers._TOWER_WORDS")
_ONE_EACH = frozenset(lexicon.phrase_tuple("clauses.ONE_EACH"))
_REASONS: frozenset[str] = lexicon.word_set("clauses.REASONS")
#: Words that end a request said without commas ("sort them please red in red blue in blue").
_ENDING: frozenset[str] = lexicon.word_set("framing._FRAGMENT_WORDS") - {"me", "here", "there"}


def _push_noun(words: list[Token]) -> tuple[list[Token], bool]:
    """ "give X a push left" / "give X two nudges" -> "X 1 times left" / "X 2 times" (True: it was one)."""
    texts = [t.text for t in words]
    for k in range(2, len(words)):
        if texts[k] not in _PUSH_NOUNS:
            continue
        j = k - 1
        while j > 1 and texts[j] in ("little", "small", "tiny", "gentle", "quick", "short", "more"):
            j -= 1
        count = texts[j]
        if count in ("a", "an") or count in COUNT_WORDS or count.isdigit():
            number = "1" if count in ("a", "an") else str(COUNT_WORDS.get(count, count))
            times = [Token(number, False, number), Token("times", False, "times")]
            return [*words[:j], *times, *words[k + 1 :]], True
    return words, False


def _count_of(words: list[str], plural: bool) -> int:
    """How many towers the words before "tower(s)" ask for: "two" -> 2, "a" -> 1, plural -> 0 (as many as fit)."""
    for word in reversed(words):
        if word in ("a", "an", "one", "single"):
            return 1
        if word in COUNT_WORDS and word not in ("once", "twice", "thrice"):
            return COUNT_WORDS[word]
        if word.isdigit():
            return int(word)
    return 0 if plural else 1


def _on_top_phrase(words: list[Token], start: int) -> NounPhrase | None:
    texts = [t.text for t in words]
    for k in range(start, len(words) - 1):
        if texts[k] == "with":
            np, j = parse_np(words, k + 1)
            if np is not None and j + 1 < len(words) + 1 and "top" in texts[j : j + 3]:
                return np
    return None


def _build(words: list[Token], text: str) -> Clause:
    """ "build a tower with the blue block on top (of the red block)", "make a tower of the cubes"."""
    texts = [t.text for t in words]
    if "tower" not in texts and "stack" not in texts and "pile" not in texts:
        mentions, _ = find_np(words, 1)
        if mentions is not None and mentions.kind not in (None, "thing", "table"):
            return Clause(ClauseKind.UNKNOWN, text, message=texts[0])
        return Clause(ClauseKind.FILLER, text)
    head = next(i for i, t in enumerate(texts) if t in ("tower", "stack", "pile"))
    towers = _count_of(texts[max(1, head - 2) : head], words[head].plural)
    k = head + 1
    objects: list[NounPhrase] = []
    top: NounPhrase | None = None
    dest: Destination | None = None
    while k < len(words):
        w = texts[k]
        if w in ("with", "of", "from", "using", "out"):
            np, j = parse_np(words, k + 1)
            if np is None:
                k += 1
                continue
            if "top" in texts[j : j + 3]:
                top = np
                rest = texts[j:]
                if "of" in rest[:3]:
                    support, jj = find_np(words, j + rest[:3].index("of") + 1)
                    if support is not None:
                        dest = Destination(Dest.ON, support)
                        j = jj
            else:
                objects.append(np)
            k = j
            continue
        if w == "on" and k + 1 < len(words) and texts[k + 1] == "top" and objects and top is None:
            top = objects.pop()
        k += 1
    if top is not None and dest is None and not objects:
        return Clause(ClauseKind.ACTION, text, verb="stack", objects=[], destination=None, top=top)
    return Clause(ClauseKind.ACTION, text, verb="stack", objects=objects, destination=dest, top=top, towers=towers)

"""The offline planner's vocabulary: words for objects, colours, actions, and text clean-up.

:func:`tokenize` turns an instruction into lower-case word tokens: marker references
("(marker_id: 3)", "with the number '3' on it", "marker 3", "block 4", "(id 2)") become
``#3`` tokens, emoticons and emoji are dropped, contractions are split, plurals are
reduced (the token keeps a ``plural`` flag) and misspelt content words are corrected with
:mod:`difflib` against the lexicon (only words the planner needs: colours, kinds, verbs).
"""

from __future__ import annotations

import json
import re
import unicodedata
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from importlib import resources
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, ValidationError
from rapidfuzz.distance import OSA

from leracs.errors import LeracsError
from leracs.planning.symbolic import lemmas
from leracs.scene.entities import COLOURS


class LexiconError(LeracsError):
    """The lexicon data file cannot be read."""


class _WordList(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")
    source: str
    words: list[str]


class _Shades(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")
    source: str
    shades: dict[str, str]


class _Table(BaseModel):
    """A word table of one reading rule: a set of words, an ordered tuple of words, word
    sequences (phrases), words mapped to a word, a flag, a number or a measure, or named
    sentence patterns (regular expressions)."""

    model_config = ConfigDict(frozen=True, extra="forbid")
    source: str
    kind: Literal["words", "sequence", "phrases", "mapping", "flags", "numbers", "measures", "patterns"]
    value: list[str] | list[list[str]] | dict[str, str] | dict[str, bool] | dict[str, int] | dict[str, list[str | bool]]


class LexiconData(BaseModel):
    """``lexicon.json``: the word lists kept as data, each with where it came from."""

    model_config = ConfigDict(frozen=True, extra="forbid")
    about: str
    function: _WordList
    grammar: _WordList
    harmless: _WordList
    colour_shades: _Shades
    tables: dict[str, _Table] = {}


def _load_data() -> LexiconData:
    try:
        raw = resources.files("leracs.planning.symbolic").joinpath("lexicon.json").read_text("utf-8")
        return LexiconData.model_validate(json.loads(raw))
    except (OSError, ValueError, ValidationError) as exc:
        raise LexiconError(f"cannot read the planner's lexicon.json: {exc}") from None


DATA = _load_data()


def _table(key: str, kind: str) -> Any:
    table = DATA.tables.get(key)
    if table is None or table.kind != kind:
        raise LexiconError(f"lexicon.json has no {kind} table {key!r}")
    return table.value


def word_set(key: str) -> frozenset[str]:
    """The words of table *key* ("module.NAME") of ``lexicon.json``."""
    return frozenset(_table(key, "words"))


class _WordSets(dict[str, frozenset[str]]):
    """Every words table of ``lexicon.json`` by key ("module.NAME"), each loaded once."""

    def __missing__(self, key: str) -> frozenset[str]:
        raise LexiconError(f"lexicon.json has no words table {key!r}")


#: The word sets the readers compare tokens against, by table key: one table for all of
#: them, so a reader indexes it (``WORDS["requests._MODALS"]``) instead of declaring its own.
WORDS: Mapping[str, frozenset[str]] = _WordSets(
    {key: word_set(key) for key, table in DATA.tables.items() if table.kind == "words"}
)


def word_tuple(key: str) -> tuple[str, ...]:
    """The words of table *key*, in order."""
    return tuple(_table(key, "sequence"))


def phrase_tuple(key: str) -> tuple[tuple[str, ...], ...]:
    """The word sequences of table *key* ("i want you to", ...)."""
    return tuple(tuple(phrase) for phrase in _table(key, "phrases"))


def word_map(key: str) -> dict[str, str]:
    """Table *key*: words to the word they stand for."""
    return dict(_table(key, "mapping"))


def flag_map(key: str) -> dict[str, bool]:
    """Table *key*: words to a flag (a side: True is left)."""
    return dict(_table(key, "flags"))


def number_map(key: str) -> dict[str, int]:
    """Table *key*: words to a number (an ordinal, a count)."""
    return dict(_table(key, "numbers"))


def measure_map(key: str) -> dict[str, tuple[str, bool]]:
    """Table *key*: words to (the measure they rank by, whether the most of it is meant)."""
    return {word: (str(pair[0]), bool(pair[1])) for word, pair in _table(key, "measures").items()}


def pattern_map(key: str) -> dict[str, re.Pattern[str]]:
    """Table *key*: names to compiled sentence patterns (flags written inline, ``(?i)``)."""
    try:
        return {name: re.compile(pattern) for name, pattern in _table(key, "patterns").items()}
    except re.error as exc:
        raise LexiconError(f"lexicon.json table {key!r} holds a bad pattern: {exc}") from None


if bad := {c for c in DATA.colour_shades.shades.values() if c not in COLOURS}:
    raise LexiconError(f"lexicon.json maps shades to unknown colours {sorted(bad)}; allowed: {', '.join(COLOURS)}")

# ---- objects -----------------------------------------------------------------------------
#: Head nouns -> the entity kind they name ("block" is a cube; "box" is a case).
KIND_WORDS: dict[str, str] = word_map("lexicon.KIND_WORDS")
#: Adjectives that change the kind of the head noun ("rectangular block").
KIND_ADJECTIVES = word_map("lexicon.KIND_ADJECTIVES")
COLOUR_WORDS: dict[str, str] = {c: c for c in COLOURS} | word_map("lexicon.COLOUR_WORDS")
#: Shades read as the scene colour nearest to them ("crimson" is red); never typo targets.
COLOUR_SHADES: dict[str, str] = dict(DATA.colour_shades.shades)
#: Kinds that stand for any graspable object.
GENERIC_KINDS = ("thing",)

# ---- feedback on a plan ----------------------------------------------------------------
#: The sentence shapes of goal edits read from feedback (:mod:`.goal_edits`), by name.
EDIT_PATTERNS: dict[str, re.Pattern[str]] = pattern_map("goal_edits.PATTERNS")
#: Openers of feedback that change nothing ("no,", "sorry", "that is wrong").
EDIT_OPENERS: tuple[str, ...] = word_tuple("goal_edits.OPENERS")
#: Cues that a sentence of feedback replaces the whole goal, or adds a step to it.
EDIT_REPLACE_ALL: tuple[str, ...] = word_tuple("goal_edits.REPLACE_ALL")
EDIT_ADD_CUES: tuple[str, ...] = word_tuple("goal_edits.ADD_CUES")
#: Words that may stand before a destination in a correction ("no, I want it in ...").
EDIT_LEAD_WORDS: frozenset[str] = word_set("goal_edits.LEAD_WORDS")

# ---- actions -----------------------------------------------------------------------------
#: Verbs -> the action class they start.
VERBS: dict[str, str] = word_map("lexicon.VERBS")
#: Things the robot has no primitive for; the clause is refused, never turned into a step.
IMPOSSIBLE_VERBS: dict[str, str] = word_map("lexicon.IMPOSSIBLE_VERBS")
#: Words that start a clause which asks nothing of the robot (politeness, remarks).
FILLER_STARTS = word_set("lexicon.FILLER_STARTS")
#: Words that negate a clause ("don't move the other objects"): a constraint, not a task.
NEGATIONS = word_set("lexicon.NEGATIONS")
#: Polite or framing words dropped at the start of a clause.
PREFIX_WORDS = word_set("lexicon.PREFIX_WORDS")
#: Word sequences dropped at the start of a clause.
PREFIX_PHRASES = phrase_tuple("lexicon.PREFIX_PHRASES")
#: Words that open a relative clause behind a noun ("the cube that is not red").
RELATIVE_LEADS = phrase_tuple("lexicon.RELATIVE_LEADS")
#: Words that leave objects out of a noun phrase ("all the cubes except the red one").
EXCEPT_LEADS = phrase_tuple("lexicon.EXCEPT_LEADS")
#: Words that start a correction of the clause before ("no, the red case", "actually in the blue one").
CORRECTION_WORDS = word_set("lexicon.CORRECTION_WORDS")
#: Words that start a condition on the scene ("if the red cube is in the blue case, ...").
CONDITION_WORDS = word_set("lexicon.CONDITION_WORDS")
#: The words of :data:`EXCEPT_LEADS` that say something is left out.
EXCEPT_WORDS = word_set("lexicon.EXCEPT_WORDS")
#: Ordinal-free counts for pushes.
COUNT_WORDS = number_map("lexicon.COUNT_WORDS")
#: Direction words -> registry directions (robot base frame: forward = +x, left = +y).
DIRECTION_WORDS = word_map("lexicon.DIRECTION_WORDS")
#: Places on the table the robot cannot carry an object to (there is no such primitive).
TABLE_PLACES = word_set("lexicon.TABLE_PLACES")
ADVERB_STOP = word_set("lexicon.ADVERB_STOP")

#: State words of end-state requests ("X belongs in Y", "X should end up in Y").
STATE_VERBS = word_set("lexicon.STATE_VERBS")
#: Words the typo corrector may produce (content words whose spelling matters).
_CORRECTABLE = sorted(
    set(KIND_WORDS) | set(KIND_ADJECTIVES) | set(COLOUR_WORDS) | set(VERBS) | set(IMPOSSIBLE_VERBS)
    | {w + "s" for w in KIND_WORDS} | {"boxes"}
    | set(DIRECTION_WORDS) | word_set("lexicon._CORRECTABLE")
)
#: Nouns a misspelt head noun may stand for ("cubs" after "the red").
_NOUNS = sorted(set(KIND_WORDS) | {w + "s" for w in KIND_WORDS} | {"boxes"} | set(COLOUR_WORDS))
#: Words after which a noun (or a colour) is expected.
_NOUN_BEFORE = word_set("lexicon._NOUN_BEFORE") | set(COLOUR_WORDS)
#: Common words that look like lexicon words but must never be "corrected".
_KEEP = word_set("lexicon._KEEP") | set(measure_map("spatial.BEFORE")) | set(number_map("destinations.FRACTIONS"))
#: Frequent misspellings difflib cannot fix safely (too short, or too far).
TYPOS = word_map("lexicon.TYPOS")
#: Nouns that name an action the robot cannot do ("make a full rotation").
IMPOSSIBLE_NOUNS: dict[str, str] = word_map("lexicon.IMPOSSIBLE_NOUNS")


@dataclass(frozen=True)
class Token:
    """One word of an instruction: its lexicon form, plural flag and original spelling."""

    text: str
    plural: bool = False
    surface: str = ""
    #: The word was read by its position: an unknown word one edit from one lexicon word of
    #: the class expected there ("pu the red cube": "put"); the reply says so.
    guessed: bool = False

    @property
    def marker(self) -> str | None:
        return self.text[1:] if self.text.startswith("#") else None


_MARKER_WORDS = (
    r"(?:marker[\s_-]*id|marker[\s_-]*number|aruco(?:[\s_-]*marker)?(?:[\s_-]*id)?|marker|id"
    r"|number|no\.?|nr\.?|label|tag|#)"
)
_QUOTED_NUMBER = r"""[\s:=]*["'`]*\s*(\d{1,3})(?!\d)\s*["'`]*"""
_MARKER_PATTERNS = (
    # (marker_id: 3), (id 2), (#4), (3)
    re.compile(r"\(\s*(?:" + _MARKER_WORDS + r")?" + _QUOTED_NUMBER + r"\s*\)"),
    # with the number '3' on it, with marker 3
    re.compile(
        r"\b(?:with|having|bearing|showing)\s+(?:the\s+|a\s+)?" + _MARKER_WORDS + _QUOTED_NUMBER
        + r"(?:\s+(?:on\s+it|written\s+on\s+it|printed\s+on\s+it))?"
    ),
    # labelled 3, marked with number 3
    re.compile(
        r"\b(?:labell?ed|marked|tagged|numbered)\s+(?:with\s+)?(?:the\s+|a\s+)?(?:" + _MARKER_WORDS
        + r")?" + _QUOTED_NUMBER
    ),
    # marker 3, marker id 3, number 3, id 3
    re.compile(r"\b" + _MARKER_WORDS + _QUOTED_NUMBER),
)
#: Kind words a number can follow as a marker id: "block 4", "case 1", "container two".
_NUMBERED_KINDS = word_tuple("lexicon._NUMBERED_KINDS")
# A kind word followed by its number (not "cube 2 times", "case 1 push").
#: "the right holder, 4": a number said after a kind and a comma, at the end of a sentence, is its marker.
_KIND_COMMA_NUMBER = re.compile(r"\b((?:" + "|".join(_NUMBERED_KINDS) + r"))\s*,\s*(\d{1,3})(?=\s*(?:$|[.;!?]))")
_KIND_NUMBER = re.compile(
    r"\b((?:" + "|".join(_NUMBERED_KINDS) + r")(?:es|s)?)\s+[\"'`]*(\d{1,3})(?!\d)[\"'`]*"
    r"(?!\s*(?:(?:little|small|tiny|gentle|quick|short|more)\s+)?"
    r"(?:" + "|".join(sorted(map(re.escape, WORDS["counts.STEPS"]), key=len, reverse=True))
    + r"|cm|centimet|mm|inch|degrees?|deg\b"
    + "".join(rf"|{part}\b" for part in number_map("destinations.FRACTIONS")) + "))"
)
#: "x2", "2x", "x 3": a count of pushes ("push it right x2").
_TIMES = re.compile(r"(?:\bx\s?(\d{1,2})\b|\b(\d{1,2})\s?x\b)")
#: Bare numbers on both sides of a relation are marker ids ("target state: 3 in 1, 4 on 5").
_ID_RELATION = re.compile(r"(?<![\w#.])(\d{1,3})\s+(in|into|inside|on|onto)\s+(\d{1,3})(?!\w|\.\d|\s*(?:cm|mm|times?))")
_ARROW = re.compile(r"\s*(?:->|=>|-->|→|⟶)\s*")
_DIGITS = {w: str(k) for k, w in enumerate(("zero", "one", "two", "three", "four", "five", "six", "seven",
                                             "eight", "nine", "ten"))}
_NUMBER_WORD = re.compile(
    r"\b(marker|number|id|no\.?|nr\.?|label|tag|#|" + "|".join(_NUMBERED_KINDS) + r")\s+(" + "|".join(_DIGITS) + r")\b"
)
# "markers 5 and 0", "ids 3 and 4", "marker ids 3, 4": one #N each
_ID_LIST = re.compile(r"\b(markers|ids|marker ids|numbers|tags)\s+((?:\d{1,3}(?:\s*(?:,|and|&|or)\s*)?)+)")
# "holders 0 and 4", "cubes 3 or 4": the kind stays, each number is a marker
_KIND_LIST = re.compile(
    r"\b(holders|cases|cubes|blocks|boxes|drawers|rectangles|objects|items)\s+(\d{1,3}\s*(?:,|and|&|or)\s*\d{1,3}"
    r"(?:\s*(?:,|and|&|or)\s*\d{1,3})*)"
)
_EMOTICON = re.compile(
    r"(?:(?<=\s)|^)(?:[:;=8x][-o^']?[)(\]\[dp/\\|*@3]+|<3|\^_?\^|:'\()(?=\s|$|[.!?,'\"])"
)
_NON_TEXT = re.compile(r"[^a-z0-9#\s.,;!?'\-]")
#: Contractions (a pattern and what it becomes), applied in order.
_CONTRACTIONS = tuple(word_map("lexicon._CONTRACTIONS").items())
#: "where the cube happens to be" / "currently is": where it is.
_HAPPENS = re.compile(r"\b(?:happens?|happened|seems?) to be\b|\bis currently\b|\bcurrently is\b")
#: "the spot (that is) occupied by the cube": the spot of the cube.
_OCCUPIED = re.compile(
    r"\b(position|spot|place|location)\s+(?:that\s+is\s+|which\s+is\s+)?(?:currently\s+|now\s+)?"
    r"(?:occupied|taken|held)\s+by\b"
)
#: "#3's position" after the marker pattern ate the quote: "#3 position".
_MARKER_POSSESSIVE = re.compile(r"(#\d+)\s*'?s\b")
#: Goal literals written out ("inside(5, 1)", "on_top(3, 5)", "at_position_of(4, 3)", "opendrawer(0)").
_LITERAL = re.compile(r"\b(inside|in|on_top|on|ontop|at_position_of|drawer_open|opendrawer|open_drawer)\s*"
                      r"\(\s*(\d{1,3})\s*(?:,\s*(\d{1,3})\s*)?\)")


def _literal_words(match: re.Match[str]) -> str:
    name, first, second = match.group(1), match.group(2), match.group(3)
    if name in ("drawer_open", "opendrawer", "open_drawer"):
        return f" open holder #{int(first)} "
    if second is None:
        return match.group(0)
    relation = {"inside": "into", "in": "into", "at_position_of": "to the position of"}.get(name, "onto")
    verb = "push" if name == "at_position_of" else "put"
    return f" {verb} #{int(first)} {relation} #{int(second)} "


_DASH = re.compile(r"\s+-{1,2}\s+|\s*[\u2013\u2014]\s*")
_ARROWS = r"(?:->|=>|-->|→|⟶)"
_CLAUSE_END = r"(?=\s*(?:$|[,.;!?]|(?:and|then|first|as|too|also|now|please|thanks)\b))"
#: A bare number next to an arrow, or alone after "open", "into" or
#: "position of", is a marker id ("3 -> 1", "open 0", "pos of 0").
_BARE_IDS = (
    re.compile(r"(?<![\w#.])()(\d{1,3})(?=\s*" + _ARROWS + ")"),
    re.compile(r"(" + _ARROWS + r")\s*(\d{1,3})(?!\w|\.\d)"),
    re.compile(r"\b(open\s+|into\s+|(?:pos|position|spot|place)\s+of\s+)(\d{1,3})" + _CLAUSE_END),
    # "in pos 4", "rack position 0, open it": a place word before a number (not "position 3 in ...")
    re.compile(r"(?:\b(in|into|at|to|on)\s+(?:the\s+)?|^)(?:" + "|".join(word_tuple("lexicon.POSITION_WORDS"))
               + r")\s+(\d{1,3})(?=\s*(?:$|[,.;!?]|and\b|then\b))"),
)
_LEAD_VERBS = sorted(set(VERBS) | {typo for typo, fixed in TYPOS.items() if fixed.split()[0] in VERBS}, key=len)
#: A bare number before a verb at the start of a clause is a marker id ("0 handover").
_LEAD_ID = re.compile(r"(?:^|(?<=[.!?;,] ))(\d{1,3})\s+(?=(?:" + "|".join(reversed(_LEAD_VERBS)) + r")\b)")
#: "1" for "one" after a colour or a place word, or before "of" ("the red 1", "the other 1", "1 of the cubes").
_ONE_AFTER = "|".join((*COLOUR_WORDS, *word_tuple("lexicon.ONE_AFTER")))
_ONE = re.compile(r"(?<![\w#.])()1(?=\s+of\b)|\b((?:" + _ONE_AFTER + r") )1(?!\w|\.\d)")
#: A correction spoken without commas ("in the blue no wait the red case"): commas around it.
_SPOKEN_CORRECTION = re.compile(
    r"(?<=[a-z0-9])\s+(" + "|".join(word_tuple("lexicon.SPOKEN_CORRECTIONS")) + r")\s+(?=(?:the|in|into|on|onto)\b)"
)
_HESITATION_AFTER_AND = re.compile(
    r"\b(and|then|also),?\s+(?:" + "|".join(word_tuple("corrections.HESITATIONS")) + r")\s*,?\s+"
)
#: "this / that" before a colour points at the object as "the" does ("that blue one"; "that
#: one", "that case" stay: they point back).
_DEMONSTRATIVE = re.compile(
    r"\b(?:this|that)\s+(?=(?:" + "|".join(sorted(COLOUR_WORDS, key=len, reverse=True)) + r")\b)"
)
_THAT_ONES_SIDE = re.compile(
    r"\b(on|to)\s+(?:that|this)\s+(?:" + "|".join(sorted(KIND_WORDS, key=len, reverse=True)) + r")(?:'s)?\s+"
    r"(left|right)\b"
)
#: "right" that only stresses a place ("right up next to it", "right behind the case").
_RIGHT_AT = re.compile(
    r"(?<!the )(?<!to )(?<!your )(?<!my )\bright\s+(?:up\s+)?"
    r"(?=(?:next\s+to|behind|beside|against|in\s+front\s+of|on\s+top\s+of)\b)"
)
#: A noun phrase before a colon at the start of a sentence is a topic ("The box on the left: put the cube in it").
_TOPIC = re.compile(r"(?:^|(?<=[.!?;] ))(the [^:.!?;]*?):(?!\d)")
#: "the right-hand holder": the right holder.
#: "the one in the middle": "the middle one" (a place after "one" said before it).
_ONE_IN_PLACE = re.compile(r"\bthe (one|ones) (?:in|at) the (middle|centre|center)\b")
_HAND_SIDE = re.compile(r"\b(left|right)[- ]hand(?:ed)?\b(?!\s+(?:me|it|them|him|her|us|over|the|a|this|that)\b)")
_STRETCHED = re.compile(r"([a-z])\1{2,}")
_SENTENCE_END = re.compile(r"[.!?;\n]+")
_WORD = re.compile(r"#\d+|\d+(?:\.\d+)?|[a-z]+")


#: A direction said again after a comma ("left, left, left", "forward, forward").
_DIRECTION_LIST = re.compile(
    r"\b(" + "|".join(sorted(map(re.escape, DIRECTION_WORDS), key=len, reverse=True)) + r")\s*,\s*(?=\1\b)"
)


def normalise(text: str) -> str:
    """Lower-case text with marker references as ``#N`` and without emoticons or emoji."""
    out = text.replace("’", "'").replace("‘", "'").replace("“", '"').replace("”", '"')
    out = out.replace("\\", " ").lower()
    out = "".join(c for c in unicodedata.normalize("NFKD", out) if not unicodedata.combining(c))  # "sí", "olvídalo"
    out = _RIGHT_AT.sub("", out)
    out = _HESITATION_AFTER_AND.sub(r"\1 ", out)  # "... and, hmm, the yellow one ...": the line goes on
    out = _DEMONSTRATIVE.sub("the ", out)  # "... and that blue one to the left": as "the blue one"
    out = _THAT_ONES_SIDE.sub(r"\1 its \2", out)  # "next to the nearest holder, on that holder's left"
    out = _SPOKEN_CORRECTION.sub(r", \1 ", out)
    out = _HAND_SIDE.sub(r"\1", _ONE.sub(lambda m: f"{m.group(1) or m.group(2) or ''}one", out))
    out = _ONE_IN_PLACE.sub(r"the \2 \1", out)
    out = _LEAD_ID.sub(lambda m: f"#{int(m.group(1))} ", out)
    for bare in _BARE_IDS:
        out = bare.sub(lambda m: f"{m.group(1) or ''} #{int(m.group(2))}", out)
    out = _ARROW.sub(" to ", out)
    out = _DIRECTION_LIST.sub(r"\1 ", out)  # "left, left, left": three pushes, as "left left left"
    out = _DASH.sub(", ", out)  # "... -- scratch that, in the red case"
    out = _ID_RELATION.sub(lambda m: f" #{int(m.group(1))} {m.group(2)} #{int(m.group(3))} ", out)
    out = _TIMES.sub(lambda m: f" {m.group(1) or m.group(2)} times ", out)
    out = _NUMBER_WORD.sub(lambda m: f"{m.group(1)} {_DIGITS[m.group(2)]}", out)
    out = _ID_LIST.sub(lambda m: " " + " and ".join(f"#{int(d)}" for d in re.findall(r"\d+", m.group(2))) + " ", out)
    out = _KIND_LIST.sub(
        lambda m: f" {m.group(1)} " + " and ".join(f"#{int(d)}" for d in re.findall(r"\d+", m.group(2))) + " ", out
    )
    for pattern in _MARKER_PATTERNS:
        out = pattern.sub(lambda m: f" #{int(m.group(1))} ", out)
    out = _KIND_COMMA_NUMBER.sub(lambda m: f"{m.group(1)} #{int(m.group(2))}", out)
    out = _KIND_NUMBER.sub(lambda m: f"{m.group(1)} #{int(m.group(2))}", out)
    out = _EMOTICON.sub(" ", out)
    out = _HAPPENS.sub(" is ", out)
    out = _OCCUPIED.sub(lambda m: f" {m.group(1)} of ", out)
    out = _MARKER_POSSESSIVE.sub(r"\1 ", out)
    out = _LITERAL.sub(_literal_words, out)
    for contraction, replacement in _CONTRACTIONS:
        out = re.sub(contraction, replacement, out)
    out = _TOPIC.sub(r"\1, ", out)
    out = _NON_TEXT.sub(" ", out)
    out = _STRETCHED.sub(r"\1", out)  # "pleeeease", "sooo"
    return re.sub(r"[ \t]+", " ", out).strip()


def sentences(text: str) -> list[str]:
    """Split normalised text at sentence ends (. ! ? ; and new lines); decimals stay whole."""
    protected = re.sub(r"(\d)\.(\d)", r"\1<dot>\2", text)
    return [s.replace("<dot>", ".").strip() for s in _SENTENCE_END.split(protected) if s.strip()]


def in_vocabulary(word: str) -> bool:
    """Whether the planner reads *word* somewhere (or keeps it from typo correction)."""
    return word in _VOCABULARY


#: Politeness and remarks that change nothing about the task ("cheers", "don't waste time").
HARMLESS: frozenset[str] = frozenset(DATA.harmless.words)
_VOCABULARY = frozenset(_CORRECTABLE) | _KEEP | TABLE_PLACES
#: Every word the reader knows: the typed tables above and the lists of ``lexicon.json``.
KNOWN_WORDS: frozenset[str] = (
    _VOCABULARY
    | set(VERBS) | set(IMPOSSIBLE_VERBS) | set(IMPOSSIBLE_NOUNS) | FILLER_STARTS | NEGATIONS | PREFIX_WORDS
    | {w for phrase in PREFIX_PHRASES for w in phrase} | set(COUNT_WORDS) | set(DIRECTION_WORDS) | STATE_VERBS
    | ADVERB_STOP | set(COLOUR_SHADES) | {w for fixed in TYPOS.values() for w in fixed.split()} | WORDS["counts.STEPS"]
    | set(DATA.function.words) | set(DATA.grammar.words) | set(DATA.harmless.words)
    | {w for lead in (*EXCEPT_LEADS, *RELATIVE_LEADS) for w in lead}
)


def known(token: Token) -> bool:
    """Whether the reader knows *token* (a number, a marker id, a manner adverb, or a
    lexicon word in any inflection)."""
    w = token.text
    if not w.isalpha() or len(w) < 2 or w in KNOWN_WORDS or is_adverb(w):
        return True
    surface = token.surface.lower()
    return surface in KNOWN_WORDS or lemmas.lemma(w) in KNOWN_WORDS or _singular(w + "s")[0] in KNOWN_WORDS


def unknown_words(tokens: list[Token]) -> list[str]:
    """The words of *tokens* the reader does not know, in order, once each."""
    out: list[str] = []
    for token in tokens:
        if not known(token) and token.surface not in out:
            out.append(token.surface)
    return out


def _singular(word: str) -> tuple[str, bool]:
    if word in KIND_WORDS or word in COLOUR_WORDS or len(word) < 4 or not word.endswith("s"):
        return word, False
    for stem in (word[:-2], word[:-1]) if word.endswith("es") else (word[:-1],):
        if stem in KIND_WORDS:
            return stem, True
    return word, False


def correct(word: str, *, noun_slot: bool = False) -> str:
    """The lexicon word *word* is a typo of, or *word* itself (:func:`lemmas.closest`);
    in a noun slot (after "the", a colour) a known English word may be corrected too
    ("the red cubs")."""
    if word in _KEEP or word in _CORRECTABLE or word.isdigit() or word.startswith("#"):
        return word
    fixed = lemmas.closest(word, _CORRECTABLE)
    if fixed is None and noun_slot:
        fixed = lemmas.closest(word, _NOUNS, allow_known=True)
    return fixed or _swapped(word) or word


def _swapped(word: str) -> str | None:
    """The function word *word* is with two neighbouring letters swapped ("cna" -> "can"), if any."""
    if word in _FUNCTION or len(word) < 3:
        return None
    for k in range(len(word) - 1):
        candidate = word[:k] + word[k + 1] + word[k] + word[k + 2 :]
        if candidate in _FUNCTION:
            return candidate
    return None


_FUNCTION = frozenset(DATA.function.words)


def _lexical(word: str) -> str | None:
    """The lexicon form of an inflected word ("putting" -> "put", "belongs" -> "belong")."""
    base = lemmas.lemma(word)
    if base != word and (base in VERBS or base in IMPOSSIBLE_VERBS or base in STATE_VERBS):
        return base
    return None


_HESITATIONS = word_set("lexicon.HESITATIONS")
_FUNCTION = frozenset(DATA.function.words)


def tokenize(sentence: str) -> list[Token]:
    """Tokens of one normalised sentence (commas become ``,`` tokens)."""
    out: list[Token] = []
    for piece in re.split(r"(,)", sentence):
        if piece == ",":
            out.append(Token(",", surface=","))
            continue
        words: list[str] = []
        for raw in _WORD.findall(piece):
            if raw not in _HESITATIONS and not (raw in _FUNCTION and words[-1:] == [raw]):
                words += TYPOS.get(raw, raw).split()  # not "uh", nor "the" said twice ("on the um the front")
        for raw in words:
            if raw in COLOUR_SHADES:
                out.append(Token(COLOUR_SHADES[raw], False, raw))  # "crimson" is read as red
                continue
            word, plural = _singular(raw)
            if not plural and not word.startswith("#") and word not in KIND_WORDS:
                base = _lexical(word)
                fixed = base or correct(word, noun_slot=bool(out) and out[-1].text in _NOUN_BEFORE)
                word, plural = _singular(fixed) if fixed != word else (word, False)
            guess = _by_position(word, out) if word == raw else None
            if guess is not None:
                word, plural = _singular(guess)
            out.append(Token(word, plural, raw, guessed=guess is not None))
    return out


def _by_position(word: str, before: list[Token]) -> str | None:
    """The one verb (at the start of a clause) or head noun (after "the", a colour) an
    unknown *word* is one edit away from ("pu" -> "put"), or None: none, or two of them."""
    if not word.isalpha() or known(Token(word, False, word)):
        return None
    since = next((k for k in range(len(before) - 1, -1, -1) if before[k].text == ","), -1)
    if all(t.text in PREFIX_WORDS for t in before[since + 1 :]):
        vocabulary: Sequence[str] = _VERB_FORMS
    elif before and before[-1].text in _NOUN_BEFORE:
        vocabulary = _NOUNS
    else:
        return None
    near = [w for w in vocabulary if abs(len(w) - len(word)) <= 1 and OSA.distance(word, w) <= 1]
    return near[0] if len(near) == 1 else None


_VERB_FORMS = sorted(set(VERBS))


def is_adverb(word: str) -> bool:
    """A manner word such as "precisely" or "gently", which changes nothing."""
    return len(word) >= 6 and word.endswith("ly") and word not in ADVERB_STOP

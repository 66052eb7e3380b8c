"""Discourse markers of a feedback turn: a turn put in the plain shape the edit readers know.

Feedback on a plan is a discourse marker and a phrase that edits one slot of the goal under
review. The markers vary more than the edits, so they are read here, by their place in the
sentence, and the sentence is rewritten into one shape per edit:

* an approval in words: only approval words and the words that may stand beside them
  ("sure, do it", "that works", "yeah that looks right to me, off you go") -- :func:`assents`;
* a request frame around the edit ("could you use the red case instead?") is dropped;
* an additive marker ("plus ...", "one more thing: ...") reads as "also ...";
* an evaluative tail ("the blue case would be better", "the blue cube goes there") is
  dropped, so that the phrase before it is read as the correction;
* "wrong case, the red one" and "wrong case, into the blue one": the phrase takes the kind the
  marker names ("the red case", "into the blue case");
* "change the case to the blue one" and "the red cube, not the blue one" read as
  "not the case, the blue case" and "not the blue cube, the red cube" (a swap);
* "any of them except the red one" reads as "not the red one".

Every word list is in ``lexicon.json`` (tables ``discourse.*``).
"""

from __future__ import annotations

import re

from leracs.planning.goal import GoalLiteral, OnTop
from leracs.planning.symbolic import lexicon
from leracs.planning.symbolic.lexicon import EDIT_PATTERNS as _P
from leracs.planning.symbolic.lexicon import KIND_WORDS, VERBS, normalise, tokenize, word_tuple
from leracs.planning.symbolic.phrases import parse_np
from leracs.planning.symbolic.references import describe_id, kind_matches
from leracs.scene.environment import Environment

_ASSENT = lexicon.word_set("discourse.ASSENT")
_ASSENT_FRAME = lexicon.word_set("discourse.ASSENT_FRAME")
_NEGATING = lexicon.word_set("discourse.NEGATING")


def _alternation(key: str) -> str:
    phrases = sorted((" ".join(p) for p in lexicon.phrase_tuple(key)), key=len, reverse=True)
    return "|".join(re.escape(p) for p in phrases)


_FRAMES = _alternation("discourse.FRAMES")
_ADDITIVES = _alternation("discourse.ADDITIVE")
_TAILS = _alternation("discourse.PREFERENCE_TAILS")
_ANY = _alternation("discourse.ANY")
_EXCEPTING = _alternation("discourse.EXCEPTING")
_FRAME = re.compile(rf"^(?:{_FRAMES})\b\s*,?\s*")
_ADDITIVE = re.compile(rf"^(?:{_ADDITIVES})\b\s*[,:]?\s*")
_TAIL = re.compile(rf"\s*,?\s*\b(?:{_TAILS})$")
_EXCEPT = re.compile(rf"^(?:{_ANY})\s+(?:{_EXCEPTING})\s+(?P<np>.+)$")
_WRONG = re.compile(r"\bwrong\s+(?P<kind>[a-z]+)\s*,?\s*(?P<rest>.+)$")
_CHANGE = re.compile(r"^(?:change|switch|swap|make)\s+(?P<old>.+?)\s+(?:to|into|for)\s+(?P<new>.+)$")
#: A remark about the object after the edit ("not holder 0, that one is reserved").
_REMARK = re.compile(r"\s*,\s*(?:that|this|it)(?: one)?\s+(?!(?:in|into|on|onto|to|instead)\b)[a-z]+[^,]*$")
_DONT_USE = re.compile(r"^(?:do not|dont|never)\s+(?:use|take|choose|pick)\s+(?P<np>.+)$")
_PLACE_LEAD = re.compile(r"^(?:in|into|inside|on|onto|on top of)\s+")
_NOT_AFTER = re.compile(r"^(?P<new>.+?)\s*,?\s+(?:and\s+)?not\s+(?P<old>.+)$")


#: Approvals that hold a negating word ("no problem", "no worries").
#: "no pushing", "no more stacking": the opener "no" is the removal itself.
_NO_ACTION = re.compile(
    r"^no\s+(?:more\s+)?(?P<kind>"
    + "|".join(sorted(map(re.escape, lexicon.word_map("goal_edits.ACTION_KINDS")), key=len, reverse=True))
    + r")(?P<rest>(?:\s+(?:part|parts|step|steps|bit|please|at all))*)$"
)
_BOTHER_WITH = _P["bother_with"]
_NO_BOTHER = re.compile(
    r"^(?:do not|dont|no need to|you do not (?:need|have) to|there is no need to)\s+(?:bother\s+)?(?:with\s+)?"
    r"(?P<verb>[a-z]+ing)\s+(?P<rest>.+)$"
)
_ASSENT_PHRASES = re.compile(r"\b(?:" + "|".join(word_tuple("discourse.ASSENT_PHRASES")) + r")\b")


def assents(text: str) -> bool:
    """Whether *text* only approves the plan: at least one approval word, every other word
    one that may stand beside an approval, and no negation ("not quite", "no, wait")."""
    words = re.findall(r"#?\w+", _ASSENT_PHRASES.sub(" ok ", normalise(text)))
    if not words or any(w in _NEGATING for w in words):
        return False
    return any(w in _ASSENT for w in words) and all(w in _ASSENT or w in _ASSENT_FRAME for w in words)


def bare_np(phrase: str) -> bool:
    """Whether *phrase* is one noun phrase and nothing else ("the red one", "marker 4")."""
    tokens = [t for t in tokenize(normalise(phrase)) if t.text != ","]
    if not tokens:
        return False
    np, end = parse_np(tokens, 0)
    return np is not None and end == len(tokens) and np.pronoun is None


def _kind_word(phrase: str) -> str | None:
    """The head noun of *phrase* when it names a kind ("case" in "the red case")."""
    for token in reversed(tokenize(normalise(phrase))):
        if token.text in KIND_WORDS and KIND_WORDS[token.text] != "thing":
            return token.surface if token.surface in KIND_WORDS else token.text
    return None


def with_kind(phrase: str, other: str) -> str:
    """*phrase* with the kind of *other* when it names none itself ("the blue one" beside
    "the case" is "the blue case")."""
    if _kind_word(phrase) is not None:
        return phrase
    kind = _kind_word(other)
    if kind is None:
        return phrase
    if re.search(r"\bone\b", phrase):
        return re.sub(r"\bone\b", kind, phrase, count=1)
    return f"{phrase} {kind}" if bare_np(f"{phrase} {kind}") else phrase


def _unstretched(text: str) -> str:
    """*text* with a stretched first marker written plainly ("noo, the red one", "yess")."""
    first, _, rest = text.partition(" ")
    plain = re.sub(r"([a-z])\1+", r"\1", first.rstrip(","))
    if first.rstrip(",") in _ASSENT | _NEGATING or plain not in _ASSENT | _NEGATING:
        return text
    return f"{plain}{first[len(first.rstrip(',')):]} {rest}".strip()


def rewrite(sentence: str) -> str:
    """*sentence* (one cleaned sentence of feedback) in its plain shape (see the module doc)."""
    text = _unstretched(sentence.strip(" ,.!?"))
    text = _NO_ACTION.sub(r"skip the \g<kind>\g<rest>", text)
    text = _BOTHER_WITH.sub(r"skip \g<np>", text)  # "dont bother with 0": "skip #0"
    bother = _NO_BOTHER.match(text)  # "dont bother opening the right one": "do not open the right one"
    if bother is not None:
        tokens = tokenize(bother.group("verb"))
        text = f"do not {tokens[0].text if tokens else bother.group('verb')} {bother.group('rest')}"
    previous = None
    while previous != text:
        previous = text
        text = _FRAME.sub("", text).strip(" ,")
        text = _ADDITIVE.sub("also ", text) if _ADDITIVE.match(text) and not text.startswith("also ") else text
        stripped = _REMARK.sub("", _TAIL.sub("", text)).strip(" ,")
        text = stripped if stripped else text
    wrong = _WRONG.search(text)
    if wrong is not None and wrong.group("kind") in KIND_WORDS:
        rest = wrong.group("rest")
        lead = _PLACE_LEAD.match(rest)
        place = rest[lead.end() :] if lead is not None else ""
        if bare_np(rest):
            text = with_kind(rest, "the " + wrong.group("kind"))
        elif lead is not None and bare_np(place):  # "wrong case, into the blue one"
            text = lead.group(0) + with_kind(place, "the " + wrong.group("kind"))
    change = _CHANGE.match(text)
    if change is not None and bare_np(change.group("old")) and bare_np(change.group("new")):
        old = change.group("old")
        return f"not {old}, {with_kind(change.group('new'), old)}"
    excepting = _EXCEPT.match(text)
    if excepting is not None and bare_np(excepting.group("np")):
        return f"not {excepting.group('np')}"
    unwanted = _DONT_USE.match(text)
    if unwanted is not None and bare_np(unwanted.group("np")):
        return f"not {unwanted.group('np')}"  # "please do not use the yellow rectangle"
    after = _NOT_AFTER.match(text)
    new = _TAIL.sub("", after.group("new")).strip(" ,") if after is not None else ""
    if after is not None and bare_np(new) and bare_np(after.group("old")):
        old = after.group("old")
        return f"not {with_kind(old, new)}, {with_kind(new, old)}"
    if after is not None and _PLACE_LEAD.match(new) and bare_np(_PLACE_LEAD.sub("", new)):
        return new  # "on the green rectangle, not the yellow one": the new destination says it all
    return text


_SAME_PLACE = re.compile(
    r"\b(?P<prep>in|into|inside|on|onto|to)\s+(?:(?P<there>there)|(?:the\s+)?same\s+(?P<kind>[a-z]+)|that\s+(?P<that>[a-z]+))\b"
)
_OTHER = re.compile(r"\bthe other (?P<kind>[a-z]+)\b")
#: "the one on top", "the cube you have just placed on top": the object the last task stacked.
_ON_TOP = re.compile(
    r"\bthe (?:one|cube|block|rectangle|thing|object|piece|top one)\s+(?:(?:that |which )?(?:is |you )?"
    r"(?:have )?(?:just )?(?:placed |put |stacked |set )?(?:on top|at the top|up top)(?: of (?:it|the other one))?)"
)
_JUST_DONE = re.compile(r"\bthe (?P<kind>[a-z]+) (?:that |which )?you (?:just |have just )?[a-z]+ed\b")


def with_places(text: str, literals: list[GoalLiteral], environment: Environment) -> str:
    """*text* with references to the last goal's places and objects named: "in the same
    case", "in there", "the holder you just opened" (unchanged where they fit no one object)."""
    places = [m for lit in literals for slot, ids in lit.slots().items() if slot != "object" for m in ids]
    everything = [m for lit in literals for ids in lit.slots().values() for m in ids]

    def one(ids: list[str], word: str | None) -> str | None:
        kind = KIND_WORDS.get(word, word) if word else None
        found = [
            m for m in dict.fromkeys(ids)
            if (e := environment.by_marker(m)) is not None and (kind in (None, "thing", "one") or kind_matches(e, kind))
        ]  # fmt: skip
        return describe_id(found[0], environment) if len(found) == 1 else None

    def place(match: re.Match[str]) -> str:
        named = one(places, match.group("kind") or match.group("that"))
        return f"{match.group('prep')} {named}" if named else match.group(0)

    def done(match: re.Match[str]) -> str:
        named = one(everything, match.group("kind"))
        return named or match.group(0)

    def other(match: re.Match[str]) -> str:
        kind = KIND_WORDS.get(match.group("kind"))
        moved = {m for lit in literals for m in lit.slots().get("object", [])}
        spare = [
            str(e.marker_id) for e in environment.objects
            if e.marker_id is not None and kind not in (None, "thing") and kind_matches(e, kind)
            and str(e.marker_id) not in moved
        ]  # fmt: skip
        return describe_id(spare[0], environment) if len(spare) == 1 and moved else match.group(0)

    def top(match: re.Match[str]) -> str:
        stacked = [lit.object[0] for lit in literals if isinstance(lit, OnTop)]
        return describe_id(stacked[0], environment) if len(stacked) == 1 else match.group(0)

    return _ON_TOP.sub(top, _OTHER.sub(other, _JUST_DONE.sub(done, _SAME_PLACE.sub(place, text))))


_REMARK_CLAUSE = re.compile(r"^(?:the\s+)?(?:" + "|".join(lexicon.word_tuple("turns.REMARK_OPENERS")) + r")\b")


_REASON = re.compile(r"^(?:" + "|".join(lexicon.word_tuple("turns.REASON_OPENERS")) + r")\b")


def is_remark(clause: str) -> bool:
    """A remark beside an edit ("red is yucky", "cause the middle one is our spare slot"):
    a statement with no action verb and no marker number."""
    if _REASON.match(clause):
        return True  # a reason, whatever it says
    words = re.findall(r"#?\w+", clause)
    return _REMARK_CLAUSE.match(clause) is not None and not any(w.startswith("#") or w in VERBS for w in words)

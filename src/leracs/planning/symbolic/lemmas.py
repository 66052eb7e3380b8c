"""Word forms: lemmas (lemminflect or simplemma) and typo correction (rapidfuzz).

Both libraries keep their data in their wheels: nothing is downloaded at run time.
:func:`lemma` gives the dictionary form of a verb or noun ("putting" -> "put", "goes" ->
"go", "boxes" -> "box"); :func:`closest` finds the lexicon word a misspelt word stands for
by the optimal-string-alignment distance (a swap of two letters counts once: "bleu" ->
"blue", "rde" -> "red"), but never changes a word the English dictionary of simplemma
knows, unless the caller says the position calls for a lexicon word (a noun after "the").

The lemmatiser was chosen by goal accuracy on the corpus's dev split (``bench/language.py
--lemmatiser``): lemminflect and simplemma scored the same there; lemminflect is used
because it lemmatises by part of speech (a verb reading first).
"""

from __future__ import annotations

import logging
from collections.abc import Iterable
from functools import cache

from rapidfuzz import process
from rapidfuzz.distance import OSA

log = logging.getLogger(__name__)

#: Which lemmatiser :func:`lemma` uses: ``lemminflect`` or ``simplemma``.
LEMMATISER = "lemminflect"
#: Words no lemmatiser may change (directions and such that look like verb forms).
_FIXED = {"left", "right", "forward", "forwards", "backwards", "towards", "as", "its", "this", "us", "his",
          "was", "has", "does", "is", "bus", "less", "across", "cross", "glass", "piece", "case", "cases",
          "dummy", "fuse", "fuses", "better", "bottom", "top", "middle", "during", "thing", "things",
          "nothing", "something", "everything", "anything", "spot", "spots", "rest", "red", "bed",
          "matching", "corresponding", "remaining", "following", "separate", "separately", "rectangular"}


_INFLECTIONS = ("s", "ed", "ing", "en", "t", "n", "d")


def use_lemmatiser(name: str) -> None:
    """Switch the lemmatiser (for the benchmark's comparison)."""
    global LEMMATISER
    if name not in ("lemminflect", "simplemma"):
        raise ValueError(f"unknown lemmatiser {name!r}; choose lemminflect or simplemma")
    LEMMATISER = name
    lemma.cache_clear()


@cache
def lemma(word: str) -> str:
    """The dictionary form of *word* (a verb reading first, then a noun), or *word*."""
    if word in _FIXED or len(word) < 4 or not word.isalpha() or not word.endswith(_INFLECTIONS):
        return word  # only inflected forms change ("for" is not a form of "form")
    if LEMMATISER == "simplemma":
        import simplemma

        return str(simplemma.lemmatize(word, lang="en"))
    import lemminflect

    for upos in ("VERB", "NOUN"):
        forms = lemminflect.getLemma(word, upos=upos, lemmatize_oov=False)
        if forms and forms[0] != word:
            return str(forms[0])
    return word


@cache
def known(word: str) -> bool:
    """Whether *word* is an English word (simplemma's English dictionary)."""
    import lemminflect
    import simplemma

    # simplemma's list also holds frequent misspellings ("positon"): from four letters lemminflect must know
    # the word too; it has no function words ("for"), so shorter words need simplemma only
    if not simplemma.is_known(word, lang="en"):
        return False
    return len(word) <= 3 or bool(lemminflect.getAllLemmas(word))


def closest(word: str, vocabulary: Iterable[str], *, allow_known: bool = False) -> str | None:
    """The vocabulary word *word* is a typo of (one edit for short words, two from 7
    letters), or None; known English words are left alone unless *allow_known*."""
    if len(word) < 3 or not word.isalpha() or (not allow_known and known(word)):
        return None
    limit = 1 if len(word) < 7 else 2
    choices = [w for w in vocabulary if abs(len(w) - len(word)) <= limit]
    found = process.extract(word, choices, scorer=OSA.distance, limit=4, score_cutoff=limit)
    if not found:
        return None
    best = min(d for _, d, _ in found)
    tied = sorted({_number(w, word, choices) for w, d, _ in found if d == best})
    # Prefer a swap of letters ("opne" -> "open", not "one"), then the same first letter, then the same length.
    rank = {w: (sorted(w) != sorted(word), w[0] != word[0], (0, 1, 2)[min(2, max(0, len(word) - len(w) + 1))])
            for w in tied}
    tied.sort(key=lambda w: rank[w])
    if len(tied) > 1 and rank[tied[0]] == rank[tied[1]]:
        return None  # two readings: leave it
    pick = tied[0]
    if len(word) <= 4 and rank[pick][1] and rank[pick][0]:
        return None  # "cat" -> "bat" is not a typo; "rde" -> "red" is
    return pick


def _number(candidate: str, word: str, choices: list[str]) -> str:
    """One of "cube" / "cubes" for a tie between them: the one whose plural matches *word*."""
    if candidate.endswith("s") and not word.endswith("s") and candidate[:-1] in choices:
        return candidate[:-1]
    if not candidate.endswith("s") and word.endswith("s") and candidate + "s" in choices:
        return candidate + "s"
    return candidate

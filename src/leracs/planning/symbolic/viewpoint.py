"""A user who says they face the robot across the table ("I'm opposite you", "my left is
your right"): their sides and "toward me" are turned into the robot's before the text is
read. Without such words the user stands behind the robot and sees its sides (see
:mod:`.spatial`)."""

from __future__ import annotations

import re

from leracs.planning.symbolic import lexicon

_FACING = re.compile(
    r"\b(?:" + "|".join(r"\s+".join(map(re.escape, p)) for p in lexicon.phrase_tuple("viewpoint.FACING")) + r")\b",
    re.IGNORECASE,
)
#: Words of the speaker's own place ("toward me") -> the robot's words for the same place.
_FROM_ME: dict[str, str] = lexicon.word_map("viewpoint.FROM_ME")
_ME = re.compile(
    r"\b(" + "|".join(re.escape(p).replace(r"\ ", r"\s+") for p in sorted(_FROM_ME, key=len, reverse=True)) + r")\b",
    re.IGNORECASE,
)
_SIDES: dict[str, str] = lexicon.word_map("viewpoint.SIDES")
#: A side word, and the word before it if that says whose side it is ("my left", "your right").
_SIDE = re.compile(
    r"\b(?:(my|your|its|the\s+robot's|robot's)\s+)?(" + "|".join(sorted(_SIDES, key=len, reverse=True)) + r")\b",
    re.IGNORECASE,
)
#: A piece of a sentence: between punctuation.
_PIECE = re.compile(r"[^.,;:!?]+[.,;:!?]*")


def as_robot_sees(text: str) -> tuple[str, bool]:
    """*text* in the robot's sides, and whether the user said they face it; the words that
    say so are left out."""
    if not _FACING.search(text):
        return text, False
    pieces = []
    for piece in _PIECE.findall(text):
        if _FACING.search(piece):
            rest = _FACING.sub(" ", piece)
            if not lexicon.KIND_WORDS.keys() & set(re.findall(r"[a-z]+", rest.lower())):
                continue  # "I'm facing you across the table,": only says where the user stands
            piece = rest
        pieces.append(piece)
    turned = _ME.sub(lambda m: _FROM_ME[" ".join(m.group(1).lower().split())], " ".join(pieces))
    return _SIDE.sub(_mirrored, turned), True


def _mirrored(match: re.Match[str]) -> str:
    owner, side = match.group(1), match.group(2).lower()
    if owner is not None and owner.lower() != "my":
        return match.group(0)  # "your left": the robot's own side already
    return ("the " if owner else "") + _SIDES[side]  # "my left" -> "the right", as the robot sees it

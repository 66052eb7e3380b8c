"""Words of an acting clause the planner did not read: an unknown word ("turn it upside
down", "on the gizmo") or a colour that belongs to none of its noun phrases makes it ask."""

from __future__ import annotations

from leracs.planning.symbolic import lexicon
from leracs.planning.symbolic.clauses import Clause, ClauseKind
from leracs.planning.symbolic.lexicon import COLOUR_WORDS, EXCEPT_WORDS, Token, tokenize, unknown_words
from leracs.planning.symbolic.literals import Context
from leracs.planning.symbolic.phrases import find_np
from leracs.planning.symbolic.references import NounPhrase, on_the_table


def _unread_colours(tokens: list[Token], phrases: list[NounPhrase]) -> list[str]:
    """Colour words of an acting clause that none of its noun phrases read ("put the cube
    in the case green"): dropped words that may change the goal. A colour after "not",
    "instead of" or "rather than" only rules something out; one after "or" offers an
    alternative (any one will do)."""
    read = _colours_read(phrases)
    out = []
    for k, token in enumerate(tokens):
        ruled_out = any(t.text in ("not", "instead", "than", "or") for t in tokens[max(0, k - 4) : k])
        if token.text in COLOUR_WORDS and COLOUR_WORDS[token.text] not in read and not ruled_out:
            out.append(token.surface)
        elif token.marker is not None and token.marker not in read and not ruled_out:
            out.append(f"marker {token.marker}")
    return out


def _colours_read(phrases: list[NounPhrase]) -> set[str]:
    """Every colour and marker id the noun phrases read (their own, those they rule out,
    their anchors')."""
    out: set[str] = set()
    for np in phrases:
        out |= {*np.colours, *np.not_colours, *([np.marker] if np.marker is not None else [])}
        anchors = [a for q in np.places for a in (q.anchor, q.anchor2) if a is not None]
        out |= _colours_read(np.excluded + anchors)
    return out


_DEGREE_WORDS = lexicon.word_set("language.DEGREE_WORDS")
#: Clause kinds whose words become goal literals: an unknown word in them may change the goal.
_ACTING = ("action", "ellipsis", "same", "conjunct")


def asks_unknown(ctx: Context, clause: Clause) -> bool:
    """Ask about the words of an acting clause the lexicon does not know ("turn it upside
    down", "on the gizmo"): they may change what is meant, so nothing is guessed."""
    tokens = tokenize(clause.text.lower())
    if clause.kind == ClauseKind.FILLER and tokens and unknown_words(tokens[:1]) and find_np(tokens, 1)[0] is not None:
        clause = Clause(ClauseKind.ACTION, clause.text)  # "... and wiggle it": an unknown verb on an object
    if clause.kind not in _ACTING:
        return False
    unknown = unknown_words(tokens)
    phrases = [*clause.objects, *([clause.destination.np] if clause.destination and clause.destination.np else [])]
    if not any(np.excluded for np in phrases):
        unknown += [t.surface for t in tokens if t.text in EXCEPT_WORDS]  # "except" that left nothing out
    if not any(np.places for np in phrases) and clause.verb != "push":
        unknown += [t.surface for t in tokens if t.text in _DEGREE_WORDS]  # "whichever cube is closer to ..."
    unread = [] if clause.corrected or clause.sort or clause.verb == "stack" else _unread_colours(tokens, phrases)
    if unread and not unknown:
        said = ", ".join(f'"{w}"' for w in unread)
        ctx.ask(f'I did not see what {said} belongs to in "{clause.text}"; could you say it another way?')
        return True
    if not unknown:
        return False
    said = ", ".join(f'"{w}"' for w in unknown)
    word = "word" if len(unknown) == 1 else "words"
    ctx.ask(
        f'I do not know the {word} {said} in "{clause.text}"; on the table are {on_the_table(ctx.environment)}. '
        "Could you say it in other words?"
    )
    return True

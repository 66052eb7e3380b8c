"""Steps in the order they are done, whatever order they are said in: "give me the green
rectangle, but only after the yellow one has gone into the blue case", "stack the red cube on
the blue one, but before you do, push the blue cube back", "before you hand me the blue one,
put the red one in its case", and across sentences "... . Before that, open holder 0."."""

from __future__ import annotations

from leracs.planning.symbolic import lexicon
from leracs.planning.symbolic.lexicon import VERBS, Token, tokenize
from leracs.planning.symbolic.phrases import parse_np

#: Words that make the clause after them happen first ("after", "once", "but only after").
_AFTER: tuple[tuple[str, ...], ...] = lexicon.phrase_tuple("ordering.AFTER")
#: Words that make the clause after them happen later ("before", "but before").
_BEFORE: tuple[tuple[str, ...], ...] = lexicon.phrase_tuple("ordering.BEFORE")
#: After "before": words that stand for the step said before ("before you do (that)").
_DOING_IT: tuple[tuple[str, ...], ...] = lexicon.phrase_tuple("ordering.DOING_IT")
#: A sentence that starts so is done before the sentence before it ("Before that, ...").
_FIRST: tuple[tuple[str, ...], ...] = lexicon.phrase_tuple("ordering.FIRST")
#: Perfect tenses said of a step done first, in the present the reader knows ("has gone into").
_PERFECT: dict[str, str] = lexicon.word_map("ordering.PERFECT")
_YOU: frozenset[str] = lexicon.word_set("ordering.YOU")


def _tok(word: str) -> Token:
    return Token(word, False, word)


def _lead(texts: list[str], k: int, leads: tuple[tuple[str, ...], ...]) -> int:
    """The length of the longest of *leads* at *k*, or 0."""
    return max((len(p) for p in leads if tuple(texts[k : k + len(p)]) == p), default=0)


def _step(tokens: list[Token]) -> list[Token] | None:
    """*tokens* as a step of its own ("you have put X in Y" -> "put X in Y", "the yellow one
    has gone into the blue case" -> "the yellow one goes into ..."), or None if it is none."""
    texts = [t.text for t in tokens]
    k = 0
    while k < len(texts) and texts[k] in _YOU:
        k += 1  # "after you have put ..."
    rest = tokens[k:]
    if not rest:
        return None
    if rest[0].text in VERBS:
        return rest
    np, end = parse_np(rest, 0)
    if np is None or np.pronoun is not None or end >= len(rest):
        return None
    said = " ".join(t.text for t in rest[end : end + 2])
    if said in _PERFECT:
        return [*rest[:end], *tokenize(_PERFECT[said]), *rest[end + 2 :]]
    return rest


def _last_np(tokens: list[Token]) -> list[Token]:
    """The tokens of the last noun phrase (not a pronoun) in *tokens*, or "it" when there is none."""
    found: list[Token] = [_tok("it")]
    i = 0
    while i < len(tokens):
        np, end = parse_np(tokens, i)
        if np is not None and np.pronoun is None and end > i:
            found = tokens[i:end]
            i = end
            continue
        i += 1
    return found


def _joined(first: list[Token], then: list[Token]) -> list[Token]:
    if [t.text for t in first[1:]] in (["it"], ["them"]):
        first = [first[0], *_last_np(then)]  # "put the fuse in holder 0 after opening it"
    while then and then[-1].text in (",", "and", "but"):
        then = then[:-1]
    return [*first, _tok(","), _tok("then"), *then]


def in_order(tokens: list[Token]) -> list[Token]:
    """One sentence with its steps in the order they are done."""
    texts = [t.text for t in tokens]
    for k in range(len(texts) - 1):
        after, before = _lead(texts, k, _AFTER), _lead(texts, k, _BEFORE)
        n = max(after, before)
        if not n or texts[k + n : k + n + 1] in (["that"], ["this"], ["which"]):
            continue  # "after that": said in order
        if k == 0:  # "after X, Y" / "before X, Y"
            comma = next((j for j in range(n, len(texts)) if texts[j] == ","), None)
            step = _step(tokens[n:comma]) if comma is not None else None
            if step is None or comma is None or comma + 1 >= len(texts):
                continue
            rest = tokens[comma + 1 :]
            return _joined(step, rest) if after else _joined(rest, step)
        done = _lead(texts, k + n, _DOING_IT) if before else 0
        if done:  # "X, but before you do, Y": Y first
            j = k + n + done + (texts[k + n + done : k + n + done + 1] == [","])
            if j < len(texts):
                return _joined(tokens[j:], tokens[:k])
            continue
        step = _step(tokens[k + n :])
        if step is None:
            continue
        return _joined(step, tokens[:k]) if after else _joined(tokens[:k], step)
    return tokens


def sentences_in_order(read: list[list[Token]]) -> list[list[Token]]:
    """Sentences in the order they are done: one that starts "Before that," or "But first,"
    goes before the sentence before it."""
    out: list[list[Token]] = []
    for tokens in read:
        texts = [t.text for t in tokens]
        n = _lead(texts, 0, _FIRST)
        if n and out and n < len(texts):
            rest = tokens[n + (texts[n : n + 1] == [","]) :]
            out.insert(len(out) - 1, rest)
        else:
            out.append(tokens)
    return out

"""Clauses joined after they are read: bare noun phrases attach to the action before
("put the red cube in the case, and the blue one"), a destination is shared ("..., in the
blue case"), "either one on top" ends a tower, "the same with X" repeats the action."""

from __future__ import annotations

from leracs.planning.symbolic import lexicon
from leracs.planning.symbolic.clauses import Clause, ClauseKind
from leracs.planning.symbolic.phrases import Destination
from leracs.planning.symbolic.references import Mode

_CONTAINER_KINDS: frozenset[str] = lexicon.word_set("language._CONTAINER_KINDS")


def _refines_destination(last: Clause, clause: Clause) -> bool:
    """Whether *clause* is only "the blue one" after an action whose container is not yet
    named ("in the same case") while its objects are."""
    dest = last.destination
    if dest is None or dest.np is None or dest.np.kind not in _CONTAINER_KINDS or dest.np.colours or dest.np.marker:
        return False
    if len(clause.objects) != 1 or not last.objects:
        return False
    place = clause.objects[0]
    named = all(np.colours or np.marker or np.plural or np.quantifier is not None for np in last.objects)
    return named and bool(place.colours) and place.kind in (None, "thing", dest.np.kind) and place.pronoun is None


def _said_one(clause: Clause) -> bool:
    """ "one stick per crate": said with "one" and no verb of its own."""
    return clause.text.split()[:1] == ["one"]


def merge(clauses: list[Clause]) -> list[Clause]:
    """Attach bare noun phrases to the clause before; share a destination with a clause that lacks one."""
    out: list[Clause] = []
    for k, clause in enumerate(clauses):
        last = next((c for c in reversed(out) if c.kind == ClauseKind.ACTION), None)
        if (
            (
                clause.kind in (ClauseKind.ELLIPSIS, ClauseKind.CONJUNCT)
                or (clause.kind == ClauseKind.ACTION and clause.destination is None)
            )
            and last is not None
            and out[-1] is last
            and last.verb == "stack"
            and last.top is None
            and len(clause.objects) == 1
            and clause.text.split()[-2:] == ["on", "top"]
        ):
            last.top, last.towers = clause.objects[0], None  # "build a tower, blue on top", "either one on top"
            continue
        if (
            clause.kind == ClauseKind.CONJUNCT
            and last is not None
            and out[-1] is last
            and _refines_destination(last, clause)
        ):
            assert last.destination is not None and last.destination.np is not None
            place = clause.objects[0]
            place.kind = last.destination.np.kind  # "put both cubes in the same case, the blue one"
            last.destination = Destination(last.destination.kind, place)
            continue
        if last is not None and out[-1] is last and _names_in_turn(last, clause, clauses[k + 1 : k + 2]):
            continue  # "move the cubes into the blue case, the right one first, then the left one"
        if (
            clause.kind == ClauseKind.CONJUNCT
            and last is not None
            and out
            and out[-1] is last
            and last.destination is not None
            and any(np.places for np in clause.objects)
        ):
            clause.kind = ClauseKind.UNKNOWN  # "..., and the blue cube next to it": an object or a destination?
            out.append(clause)
            continue
        if clause.kind == ClauseKind.CONJUNCT and last is not None and out and out[-1] is last:
            generic = all(np.kind in (None, "thing") and not np.colours and np.marker is None for np in clause.objects)
            if not (generic and all(np.quantifier is not None or np.pronoun == "one" for np in clause.objects)):
                last.objects += clause.objects  # not "..., either one": that says any will do
            continue
        if clause.kind == ClauseKind.SAME and last is not None:
            dest = last.destination
            if clause.destination is not None and dest is not None:
                dest = Destination(dest.kind, clause.destination.np)
            out.append(
                Clause(
                    ClauseKind.ACTION,
                    clause.text,
                    verb=last.verb,
                    objects=clause.objects,
                    destination=dest,
                    sort=last.sort,
                    separate=last.separate,
                )
            )
            continue
        if (
            (clause.kind == ClauseKind.ELLIPSIS or (clause.kind == ClauseKind.ACTION and _said_one(clause)))
            and clause.separate
            and last is not None
            and out[-1] is last
            and all(np.quantifier is Mode.ANY or np.pronoun == "one" or np.text.split()[:1] == ["one"]
                    for np in clause.objects)
            and clause.objects
        ):
            last.separate = True  # "..., one block per case", "..., one stick per crate"
            continue
        if (
            clause.kind == ClauseKind.ELLIPSIS
            and not clause.objects
            and last is not None
            and out[-1] is last
            and (last.destination is None and clause.destination is not None)
        ):
            last.destination = clause.destination  # "put the blue cube where it belongs, in the blue case"
            continue
        shares = (
            clause.kind == ClauseKind.ELLIPSIS
            and last is not None
            and out[-1] is last
            and last.destination is None
            and not last.sort
            and clause.objects
            and last.verb not in ("give", "pick", "take", "open")
            and not _one_of(last, clause)
        )
        if shares and last is not None:
            last.objects += clause.objects
            last.destination = clause.destination
            last.sort = last.sort or clause.sort
            last.separate = last.separate or clause.separate
            continue
        out.append(clause)
    return out


def _one_of(last: Clause, clause: Clause) -> bool:
    """Whether *clause* only names by colour one of the objects *last* acts on ("sort the
    cubes, red in red, blue in blue"): a placement of its own, not more objects for *last*."""
    plural = any(np.plural or np.quantifier is Mode.ALL for np in last.objects)
    return plural and all(np.bare and np.kind is None and np.colours for np in clause.objects)


def _one_by_place(clause: Clause) -> bool:
    """ "the right one", "the left one first": one object named by place, nothing else."""
    if clause.kind != ClauseKind.CONJUNCT or len(clause.objects) != 1:
        return False
    np = clause.objects[0]
    return np.kind in (None, "thing") and np.pronoun is None and not np.colours and bool(np.places or np.adjectives)


def _names_in_turn(last: Clause, clause: Clause, after: list[Clause]) -> bool:
    """Whether *clause* is "the right one (first)" naming, in turn, one of the objects of
    *last* ("the cubes"), another following it; the objects are then read one by one, in
    the order said."""
    if not _one_by_place(clause) or not last.objects:
        return False
    np, whole = clause.objects[0], last.objects[0]
    plural = len(last.objects) == 1 and whole.plural and whole.kind not in (None, "thing")
    if not last.in_turn and not (plural and after and _one_by_place(after[0])):
        return False
    np.kind = whole.kind
    last.objects = [*last.objects, np] if last.in_turn else [np]
    last.in_turn = True
    return True

"""Feedback that names the plan's steps by number: "drop step 2", "swap steps 1 and 2",
"step 2 before step 1", "step 2 should use the red case too".

A step number counts the goal's literals in the order the plan does them (what ends in
the hand last): the tasks of the plan's summary ("Put the yellow rectangle into the red
case, then put the green rectangle ..."). A number past the last task names no step, and
the sentence is read otherwise.
"""

from __future__ import annotations

import re
from collections.abc import Callable

from leracs.planning.goal import GoalLiteral
from leracs.planning.symbolic.goal_edits.objects import terminal_last
from leracs.planning.symbolic.lexicon import EDIT_PATTERNS as _P
from leracs.planning.symbolic.references import describe_id
from leracs.scene.environment import Environment

Literals = list[GoalLiteral]
#: Edits one sentence of feedback makes to some literals (None when it is no edit of them).
EditOne = Callable[[str, Literals], Literals | None]

_DROP = _P["step_drop"]
_SWAP = _P["step_swap"]
_BEFORE = _P["step_before"]
_ON_STEP = _P["step_on"]
_TOO = _P["step_too"]
_MODAL = _P["step_modal"]


def _index(number: str, literals: Literals) -> int | None:
    k = int(number) - 1
    return k if 0 <= k < len(literals) else None


def step_edit(body: str, literals: Literals, edit_one: EditOne) -> tuple[Literals | None, bool]:
    """*literals* as *body* edits the steps it numbers (None when it numbers none), and
    whether the edit only reordered them; *edit_one* reads an edit of one step's literal."""
    if len(literals) < 2:
        return None, False
    literals = terminal_last(literals)
    drop = _DROP.match(body)
    if drop is not None:
        k = _index(drop.group(1), literals)
        return (None, False) if k is None else ([lit for i, lit in enumerate(literals) if i != k], False)
    swap = _SWAP.match(body)
    if swap is not None:
        a, b = _index(swap.group(1), literals), _index(swap.group(2) or swap.group(3), literals)
        if a is None or b is None or a == b:
            return None, False
        out = list(literals)
        out[a], out[b] = out[b], out[a]
        return out, True
    before = _BEFORE.match(body)
    if before is not None:
        first, then = before.group(1) or before.group(3), before.group(2)
        k = _index(first, literals)
        j = _index(then, literals) if then is not None else 0
        if k is None or j is None or k <= j:
            return None, False
        out = list(literals)
        out.insert(j, out.pop(k))
        return out, True
    on_step = _ON_STEP.match(body)
    if on_step is None:
        return None, False
    k = _index(on_step.group(1), literals)
    if k is None:
        return None, False
    rest = _MODAL.sub("", _TOO.sub("", on_step.group("rest").strip(" ,.")))
    new = edit_one(rest, [literals[k]])
    if new is None:
        return None, False
    return [*literals[:k], *new, *literals[k + 1 :]], False


def step_objects(text: str, literals: Literals, env: Environment) -> str:
    """*text* with "the one from step 1" written as the object that step moved (as written
    where the step has no single object)."""

    def one(match: re.Match[str]) -> str:
        k = _index(match.group(1), ordered)
        subject = ordered[k].subject() if k is not None else []
        return describe_id(subject[0], env) if len(subject) == 1 else match.group(0)

    ordered = terminal_last(literals)
    return _P["step_object"].sub(one, text)

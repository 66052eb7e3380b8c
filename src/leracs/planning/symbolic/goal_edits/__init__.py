"""Edits of a goal read from feedback on a plan.

One place reads what the user's answer to a plan changes about its goal:

* :mod:`.objects` -- the objects an edit is about (the ids a noun phrase names, the goal's
  ids, one id swapped for another, "it" standing for the objects in focus);
* :mod:`.edits` -- short edits read from one cleaned sentence ("red on top", "into the blue
  case", "the yellow one too"), and :mod:`.removals` those that leave steps out or reorder
  them ("skip the hand-over", "not the red one", "blue first");
* :mod:`.revision` -- whole feedback read sentence by sentence (restatements, replaced and
  swapped objects, added and removed steps, answers to a question, reports of a failed
  try) into a :class:`Revision` of the goal.

The sentence shapes and cue words are one table of ``lexicon.json``
(``goal_edits.PATTERNS`` and its word lists), read through :mod:`..lexicon`.
"""

from __future__ import annotations

from leracs.planning.symbolic.goal_edits.edits import (
    about_it,
    again_for,
    choose,
    destination,
    flip,
    meant,
    meant_swaps,
    other,
    other_swaps,
    rechoose,
    restack,
    restate,
    stack_order,
    swap,
    too,
)
from leracs.planning.symbolic.goal_edits.objects import apart, goal_ids, ids_of, replace_id, same_as_before, with_focus
from leracs.planning.symbolic.goal_edits.removals import (
    drop_kind,
    drop_literal,
    dropped,
    keep_out,
    narrow,
    place_for,
    reorder,
)
from leracs.planning.symbolic.goal_edits.revision import Revision, failure_hints, revise_goal, strip_openers

__all__ = [
    "Revision",
    "about_it",
    "again_for",
    "apart",
    "choose",
    "destination",
    "drop_kind",
    "drop_literal",
    "dropped",
    "failure_hints",
    "flip",
    "goal_ids",
    "ids_of",
    "keep_out",
    "meant",
    "meant_swaps",
    "narrow",
    "other",
    "other_swaps",
    "place_for",
    "rechoose",
    "reorder",
    "replace_id",
    "restack",
    "restate",
    "revise_goal",
    "same_as_before",
    "stack_order",
    "strip_openers",
    "swap",
    "too",
    "with_focus",
]

"""What the hand holds, kept with the arm from one execution to the next.

An execution context starts empty-handed; a run that ends with an object in the hand (a
step failed mid-transport, and the chat shows the new plan for approval before it runs)
would leave the next run's context believing the hand is empty while the gripper still
closes on the object. The executor keeps what its context holds with the arm after every
step (:func:`keep`), and a new executor on the same arm starts holding it again
(:func:`restore`) when the gripper's measured width still says "holding", the sensor the
real arm has too; a gripper that is open forgets it.
"""

from __future__ import annotations

import weakref
from typing import Any

from leracs.robot.context import ExecutionContext

_HELD: weakref.WeakKeyDictionary[Any, tuple[str, float]] = weakref.WeakKeyDictionary()


def keep(context: ExecutionContext) -> None:
    """Remember what *context* holds now (or that the hand is empty) with its arm."""
    try:
        if context.held is None:
            _HELD.pop(context.robot, None)
        else:
            _HELD[context.robot] = (context.held, context.held_offset_m)
    except TypeError:  # an arm object that takes no weak reference keeps nothing
        return


def restore(context: ExecutionContext) -> None:
    """Start *context* holding what its arm held at the end of the last run, while the
    gripper still measures a grasp."""
    if context.held is not None:
        return
    try:
        kept = _HELD.get(context.robot)
    except TypeError:
        return
    if kept is None:
        return
    if not context.robot.gripper_state().is_grasped:
        _HELD.pop(context.robot, None)
        return
    context.held, context.held_offset_m = kept

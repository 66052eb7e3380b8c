"""Checked effects: after a step, do the sensors agree that it did what it should?

The executor calls :func:`check_effect` after every step. What is checked:

* ``pick``: the fingers stopped on an object of the expected width and it came up with
  the hand (in :func:`leracs.robot.primitives.pick`, from the gripper width);
* every motion while an object is held: it is still between the fingers (the executor);
* ``push``: a look (the marker source) finds the marker where the push meant to put it;
* ``all_update``: with :attr:`EffectChecks.moved_tolerance_m` set, the markers the rest of
  the plan uses are still where the plan assumed them (someone may have moved them after
  the snapshot the plan was made on);
* ``move_to_marker`` to an object that is not a container: with
  :attr:`EffectChecks.approach_source` (the wrist camera from where the arm is, without
  moving) and ``moved_tolerance_m`` set, the object is seen below the hand where it was
  stored, before the hand goes down on it (a person may have moved it since the last look),
  and the hand then goes down where that nearer look sees it; an object not seen there is
  left to the grasp check;
* ``place``: the stored position of the placed object is a prediction until the next
  look, which the session compares (:mod:`leracs.session.recovery`).

A failed check raises :class:`~leracs.robot.base.RobotError` with a reason the session
knows how to recover from (``moved``, ``push_missed``, ``grasp_failed``, ``dropped``).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace

import numpy as np

from leracs.robot.base import RobotError
from leracs.robot.calls import Call
from leracs.robot.context import ExecutionContext
from leracs.robot.markers import MarkerMap, MarkerSource
from leracs.robot.registry import ArgType, PrimitiveRegistry


@dataclass(frozen=True)
class EffectChecks:
    """Which effects the executor checks, and how closely (m).

    push_tolerance_m: a pushed marker must be seen within this of where the push meant
        to put it (pushes land within 3-5 mm in simulation, DESIGN.md; None: no look).
    moved_tolerance_m: after ``all_update()``, a marker the remaining steps use that is
        seen further than this from its stored position fails the step with ``moved``
        (None, the default: take the fresh position and go on, the thesis's behaviour).
        Marker positions from perception are within ~1 mm; 3 cm is well above that and
        below the 5-15 cm a person moves an object.
    approach_source: markers seen from where the arm is now (the wrist camera, no motion),
        for the look before the hand goes down on an object (None: no such look).
    """

    push_tolerance_m: float | None = 0.025
    moved_tolerance_m: float | None = None
    approach_source: MarkerSource | None = None


def markers_used(steps: Sequence[Call | str], registry: PrimitiveRegistry) -> set[str]:
    """The marker ids that *steps* name (steps that do not parse are skipped)."""
    out: set[str] = set()
    for step in steps:
        try:
            call = registry.parse(step) if isinstance(step, str) else step
            specs = registry.get(call.name).args
        except Exception:  # a bad later step fails when it runs, not here
            continue
        for spec, value in zip(specs, call.args, strict=False):
            if spec.type is ArgType.MARKER_ID and isinstance(value, str):
                out.add(value)
    return out


def check_effect(
    ctx: ExecutionContext,
    call: Call,
    before: MarkerMap,
    checks: EffectChecks,
    used_later: Callable[[], set[str]],
) -> None:
    """Raise RobotError when the effect of *call* (just run on *ctx*) is not what it should be.

    *before* is the stored marker map before the step; *used_later* gives the marker ids
    the remaining steps name."""
    if call.name == "all_update" and checks.moved_tolerance_m is not None:
        _check_not_moved(ctx, before, used_later(), checks.moved_tolerance_m)
    elif call.name == "move_to_marker" and checks.approach_source is not None and checks.moved_tolerance_m is not None:
        _check_approach(ctx, call, checks.approach_source, checks.moved_tolerance_m)
    elif call.name == "push" and checks.push_tolerance_m is not None:
        _check_push(ctx, call, checks.push_tolerance_m)


def _distance_xy_m(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.linalg.norm(np.asarray(a, float)[:2] - np.asarray(b, float)[:2]))


def _check_not_moved(ctx: ExecutionContext, before: MarkerMap, used: set[str], tolerance_m: float) -> None:
    moved = []
    for key in sorted(used):
        if key in before and key in ctx.markers:
            off_m = _distance_xy_m(ctx.markers[key].position_m, before[key].position_m)
            if off_m > tolerance_m:
                moved.append(f'marker "{key}" moved {off_m * 100:.0f} cm')
    if moved:
        raise RobotError("the table changed since the plan was made: " + ", ".join(moved), reason="moved")


def _check_approach(ctx: ExecutionContext, call: Call, source: MarkerSource, tolerance_m: float) -> None:
    """Above an object (not a case, not what the hand holds): is it seen where it was stored?"""
    marker_id = call.args[0]
    assert isinstance(marker_id, str)
    stored = ctx.markers.get(marker_id)
    if stored is None or stored.is_container or marker_id == ctx.held:
        return
    seen = source.markers().get(marker_id)
    if seen is None:
        return
    off_m = _distance_xy_m(seen.position_m, stored.position_m)
    if off_m > tolerance_m:
        raise RobotError(
            f'the table changed since the plan was made: marker "{marker_id}" moved {off_m * 100:.0f} cm '
            "(seen from above it)",
            reason="moved",
        )
    # Seen from just above, a camera pose error of a degree moves the estimate about half
    # as far as from the look before: the hand goes down on the nearer view.
    ctx.markers[marker_id] = replace(stored, position_m=seen.position_m.copy(), yaw_rad=seen.yaw_rad)


def _check_push(ctx: ExecutionContext, call: Call, tolerance_m: float) -> None:
    marker_id = call.args[0]
    assert isinstance(marker_id, str)
    intended = ctx.markers[marker_id].position_m.copy()
    ctx.update_markers()  # look again: marker positions after a push are only a prediction
    seen = ctx.markers[marker_id].position_m
    off_m = _distance_xy_m(seen, intended)
    if off_m > tolerance_m:
        raise RobotError(
            f'push("{marker_id}") left the marker {off_m * 100:.0f} cm from where it should be',
            reason="push_missed",
        )

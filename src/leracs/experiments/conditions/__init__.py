"""Named, seeded conditions of real-world trouble for the validation experiment.

``clean`` is the world as modelled; ``sensor``, ``lighting``, ``calibration``,
``physics``, ``clutter`` and ``disturbance`` each add one kind of trouble (one module
each). ``a+b`` combines conditions in one world. :func:`make_condition` builds a trial's
condition from its name and the trial's seed.
"""

from __future__ import annotations

from leracs.errors import UsageError
from leracs.experiments.conditions.base import Combined, Condition
from leracs.experiments.conditions.calibration import Calibration
from leracs.experiments.conditions.clean import Clean
from leracs.experiments.conditions.clutter import Clutter, task_environment
from leracs.experiments.conditions.disturbance import Disturbance
from leracs.experiments.conditions.lighting import Lighting
from leracs.experiments.conditions.physics import Physics
from leracs.experiments.conditions.sensor import Sensor

CONDITIONS: dict[str, type[Condition]] = {
    c.name: c for c in (Clean, Sensor, Lighting, Calibration, Physics, Clutter, Disturbance)
}
CONDITION_NAMES: tuple[str, ...] = tuple(CONDITIONS)


def check_condition(name: str) -> str:
    """*name* (``a`` or ``a+b``) normalised; a one-line error names the conditions."""
    parts = [p.strip().lower() for p in name.split("+")]
    unknown = [p for p in parts if p not in CONDITIONS]
    if not name.strip() or unknown:
        names = ", ".join(CONDITION_NAMES)
        raise UsageError(f"unknown condition {name!r}; choose from: {names} (combine with +, e.g. sensor+clutter)")
    if len(set(parts)) != len(parts):
        raise UsageError(f"condition {name!r} names a part twice")
    return "+".join(parts)


def parse_conditions(text: str) -> tuple[str, ...]:
    """``clean,sensor+clutter`` -> ("clean", "sensor+clutter")."""
    names = tuple(dict.fromkeys(check_condition(p) for p in text.split(",") if p.strip()))
    if not names:
        raise UsageError(f"no condition given; choose from: {', '.join(CONDITION_NAMES)}")
    return names


def make_condition(name: str, seed: int) -> Condition:
    """The condition *name* for the trial with layout seed *seed*."""
    parts = check_condition(name).split("+")
    if len(parts) == 1:
        return CONDITIONS[parts[0]](seed)
    return Combined(seed, [CONDITIONS[p](seed) for p in parts])


__all__ = [
    "CONDITIONS",
    "CONDITION_NAMES",
    "Combined",
    "Condition",
    "check_condition",
    "make_condition",
    "parse_conditions",
    "task_environment",
]

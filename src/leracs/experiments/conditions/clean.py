"""``clean``: the world as modelled (today's simulation, nothing perturbed)."""

from __future__ import annotations

from leracs.experiments.conditions.base import Condition


class Clean(Condition):
    name = "clean"
    summary = "the world as modelled"

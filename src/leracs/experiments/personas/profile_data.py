"""The persona profiles' data (``data/profiles.json``): category traits, acceptance scores and
behaviour, the pool of offline personas, and each category's phrases."""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cache
from importlib import resources
from typing import Any

from leracs.errors import LeracsError
from leracs.experiments.personas.acceptance import SATISFACTION_ITEMS, USEFULNESS_ITEMS
from leracs.experiments.personas.bfi10 import Trait
from leracs.experiments.personas.models import PersonaCategory


class ProfileError(LeracsError):
    """Profile data that cannot be read."""


#: live in ``data/profiles.json`` (with the persona pool and the categories' phrases).
@cache
def _profile_data() -> dict[str, Any]:
    try:
        text = resources.files("leracs.experiments.personas").joinpath("data/profiles.json").read_text("utf-8")
        return dict(json.loads(text))
    except (OSError, ValueError) as exc:
        raise ProfileError(f"cannot read the persona profiles: {exc}") from None


def phrases(name: str) -> tuple[str, ...]:
    """The category phrases *name* (``saboteur_openings``, ``child_endings``, ...)."""
    return tuple(_profile_data()["phrases"][name])


# ---- category profiles -----------------------------------------------------------------------
@dataclass(frozen=True)
class Behaviour:
    """How a category acts; probabilities are per review (0..1).

    * ``false_alarm``: feedback that breaks a correct environment (saboteur);
    * ``remark``: feedback on a correct environment that changes nothing (a restated fact,
      or a re-ask the robot cannot use);
    * ``corrects_environment``: correct a wrong environment at all; ``all_at_once``: every
      correction in one message (else one per round);
    * ``reads_plan``: notice that a plan misses the goal (else approve it);
    * ``plan_remark``: feedback on a plan that reaches the goal;
    * ``uses_ids``: name objects with their marker ids when composing instructions.
    """

    false_alarm: float
    remark: float
    corrects_environment: float
    all_at_once: bool
    reads_plan: float
    plan_remark: float
    uses_ids: float


@dataclass(frozen=True)
class CategoryProfile:
    """Everything that makes a category: BFI-10 traits (1-5), acceptance before (item
    scores, -2..+2, mirrored items already turned), behaviour."""

    category: PersonaCategory
    traits: dict[Trait, float]
    acceptance_scores: dict[int, int]
    behaviour: Behaviour


def _scores(usefulness: Sequence[int], satisfaction: Sequence[int]) -> dict[int, int]:
    return dict(zip(USEFULNESS_ITEMS, usefulness, strict=True)) | dict(
        zip(SATISFACTION_ITEMS, satisfaction, strict=True)
    )


#: Before-ratings reproduce the thesis's pre-interaction means (Table 4): saboteur 0.6 /
#: -0.75, child 2 / 2, expert 1.8 / 1.5, newcomer 1.6 / 1.5, average 1.6 / 1.5. The numbers

def _profiles() -> dict[PersonaCategory, CategoryProfile]:
    out = {}
    for name, data in _profile_data()["profiles"].items():
        category = PersonaCategory(name)
        out[category] = CategoryProfile(
            category,
            {Trait(t): float(v) for t, v in data["traits"].items()},
            {int(k): int(v) for k, v in data["acceptance_scores"].items()},
            Behaviour(**data["behaviour"]),
        )
    return out



PROFILES: dict[PersonaCategory, CategoryProfile] = _profiles()

"""The AI persona experiment (thesis Sec. 2.2.2, 3.2, App. 6.2, App. 8.1-8.2).

Personas of five kinds (:mod:`.models`) with their BFI-10 results (:mod:`.bfi10`) talk
to a real chat session (:mod:`.driver`): as a chat model in the persona's role
(:mod:`.chat_persona`) or, offline, as a profile of its category (:mod:`.profiles`).
They rate the system on the van der Laan scale before and after (:mod:`.acceptance`).
:mod:`.generate` makes persona sets, :mod:`.runner` runs the experiment
(``leracs experiment personas``), :mod:`.rows` holds its result rows and
:mod:`.report` the thesis's Table 4 and Fig. 16.

Importing this package is light; the runner, the driver and the report import the session,
the planners and matplotlib when they are used.
"""

from leracs.experiments.personas.acceptance import (
    ACCEPTANCE_ITEMS,
    AcceptanceRatings,
    parse_acceptance_reply,
    satisfaction,
    usefulness,
)
from leracs.experiments.personas.bfi10 import (
    BFI10_ITEMS,
    Bfi10Administration,
    Bfi10Result,
    Trait,
    administer_bfi10,
    most_varied,
    set_variability,
    trait_scores,
)
from leracs.experiments.personas.models import (
    Persona,
    PersonaCategory,
    PersonaError,
    PersonaSet,
    load_personas,
    save_personas,
)

__all__ = [
    "ACCEPTANCE_ITEMS",
    "BFI10_ITEMS",
    "AcceptanceRatings",
    "Bfi10Administration",
    "Bfi10Result",
    "Persona",
    "PersonaCategory",
    "PersonaError",
    "PersonaSet",
    "Trait",
    "administer_bfi10",
    "load_personas",
    "most_varied",
    "parse_acceptance_reply",
    "satisfaction",
    "save_personas",
    "set_variability",
    "trait_scores",
    "usefulness",
]

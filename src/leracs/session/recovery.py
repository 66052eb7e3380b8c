"""Closed-loop recovery: what a session does when the world disagrees with the plan.

:class:`RecoveryPolicy` is the typed switch a session receives through
:attr:`leracs.session.components.Components.recovery` (the chat's default: recover, and
ask the user to approve the new plan; experiments set ``auto_approve=True``).
"""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict, Field


class RecoveryPolicy(BaseModel):
    """How a session reacts to a checked step whose effect did not happen.

    enabled: look again and plan again toward the same goal (False: stop at the mismatch,
    the open-loop behaviour). auto_approve: run the new plan without asking the user (the
    experiments); False makes the chat show the new plan for approval. max_recoveries:
    the most re-plans in one execution (bounded: never a loop)."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    enabled: bool = True
    auto_approve: bool = False
    max_recoveries: int = Field(default=2, ge=0, le=10)

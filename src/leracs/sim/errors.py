"""Errors of the simulated world."""

from leracs.errors import LeracsError


class SimError(LeracsError):
    """The simulated world cannot be built, stepped or rendered as asked."""

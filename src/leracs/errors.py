"""The root of every error LERACS raises on purpose.

Each domain package derives its own errors from :class:`LeracsError`, so callers (the
command line, the web app) can catch one type and show its one-line message.
"""


class LeracsError(Exception):
    """Something the user or a model asked for cannot be done; the message says why."""


class UsageError(LeracsError):
    """A name, id or value given by the user is not one of the allowed ones."""

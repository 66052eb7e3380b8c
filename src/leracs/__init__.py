"""LERACS: instruct a robot arm in plain language through a chat."""

from leracs.errors import LeracsError

__all__ = ["LeracsError"]
__version__ = "0.1.0"

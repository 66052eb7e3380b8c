"""The root of every error LERACS raises on purpose.

Each domain package derives its own errors from :class:`LeracsError`, so callers (the
command line, the web app) can catch one type and show its one-line message.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any


class LeracsError(Exception):
    """Something the user or a model asked for cannot be done; the message says why."""


class UsageError(LeracsError):
    """A name, id or value given by the user is not one of the allowed ones."""


def read_json_file(path: str | os.PathLike[str], what: str, error: type[LeracsError]) -> Any:
    """The JSON in the UTF-8 file *path*; a file that cannot be read or is not JSON raises
    *error* with a one-line message naming *what* it is (``"persona file"``)."""
    try:
        return json.loads(Path(path).read_text(encoding="utf-8"))
    except OSError as exc:
        raise error(f"cannot read the {what} {path}: {exc.strerror}") from None
    except json.JSONDecodeError as exc:
        raise error(f"{what} {path} is not JSON: {exc.msg} at line {exc.lineno}") from None

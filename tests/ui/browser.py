"""Chromium for the page's tests: Debian's /usr/bin/chromium driven by Playwright (never downloaded)."""

from __future__ import annotations

import os
import shutil
from pathlib import Path
from typing import Any

CHROMIUM = Path("/usr/bin/chromium")
ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]


def keep_screenshot(page: Any, folder: Path, name: str, *, full_page: bool = True) -> Path:
    """A screenshot in *folder* (the test's tmp_path), copied to LERACS_SCREENSHOT_DIR when that is set."""
    shot = folder / name
    page.screenshot(path=str(shot), full_page=full_page)
    keep = os.environ.get("LERACS_SCREENSHOT_DIR")
    if keep:
        Path(keep).mkdir(parents=True, exist_ok=True)
        shutil.copy(shot, Path(keep) / name)
    return shot

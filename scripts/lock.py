"""Write constraints.txt: the exact versions, in this venv, of everything pyproject needs.

Walks the requirements of ``leracs`` with every extra through the installed
distributions (importlib.metadata), so the file holds the project's dependency closure
and nothing else that happens to be installed. Run it after changing dependencies:
``.venv/bin/python scripts/lock.py`` (or ``bash scripts/lock.sh``). Local version labels
(``2.13.0+cpu``) are dropped: ``==2.13.0`` matches them and is what PyPI publishes.
"""

from __future__ import annotations

import re
import sys
import tomllib
from importlib import metadata
from pathlib import Path

from packaging.requirements import Requirement

ROOT = Path(__file__).resolve().parents[1]
HEADER = """\
# Exact versions that `make test` was last run with; scripts/setup.sh installs with `-c constraints.txt`.
# Regenerate after changing dependencies in pyproject.toml: bash scripts/lock.sh
# The minimum versions the code supports stay in pyproject.toml.
"""


def canonical(name: str) -> str:
    return re.sub(r"[-_.]+", "-", name).lower()


def project_requirements() -> list[Requirement]:
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    texts = list(project.get("dependencies", []))
    for extra in project.get("optional-dependencies", {}).values():
        texts.extend(extra)
    return [Requirement(text) for text in texts]


def closure(roots: list[Requirement]) -> tuple[dict[str, str], list[str]]:
    """Installed ``{name: version}`` reachable from ``roots``, and the roots not installed."""
    found: dict[str, str] = {}
    missing: list[str] = []
    todo = [(requirement, "") for requirement in roots]
    while todo:
        requirement, extra = todo.pop()
        if requirement.marker is not None and not requirement.marker.evaluate({"extra": extra}):
            continue
        name = canonical(requirement.name)
        try:
            dist = metadata.distribution(requirement.name)
        except metadata.PackageNotFoundError:
            if requirement in roots:
                missing.append(name)
            continue
        if name in found and not requirement.extras:
            continue
        found[name] = dist.version
        for text in dist.requires or []:
            child = Requirement(text)
            if child.marker is None:
                todo.append((child, ""))
            else:
                for wanted in requirement.extras or {""}:
                    todo.append((child, wanted))
    return found, missing


def main() -> int:
    found, missing = closure(project_requirements())
    lines = [f"{name}=={version.split('+')[0]}" for name, version in sorted(found.items())]
    (ROOT / "constraints.txt").write_text(HEADER + "\n".join(lines) + "\n")
    print(f"constraints.txt: {len(lines)} packages")
    if missing:
        print(f"not installed, left unpinned: {', '.join(sorted(missing))}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/env bash
# Regenerate constraints.txt from the working .venv (the versions the tests passed with).
set -euo pipefail
cd "$(dirname "$0")/.."
.venv/bin/python scripts/lock.py

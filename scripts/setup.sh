#!/usr/bin/env bash
# Set up a fresh machine: system packages for headless rendering, then .venv with the project.
set -euo pipefail
cd "$(dirname "$0")/.."

# Offscreen rendering through EGL (Mesa llvmpipe on machines without a GPU), and the
# distribution's Chromium for the browser tests (Playwright drives it; it never downloads one).
need=()
for pkg in libegl1 libegl-mesa0 libgl1-mesa-dri libgles2 chromium; do
  dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || need+=("$pkg")
done
if [ ${#need[@]} -gt 0 ]; then
  if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
    echo "setup: installing ${need[*]}"
    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${need[@]}" >/dev/null
  else
    echo "setup: missing system packages ${need[*]}; run: sudo apt-get install ${need[*]}" >&2
  fi
fi

PYTHON=${PYTHON:-python3}
if ! "$PYTHON" -c 'import sys; sys.exit(sys.version_info < (3, 11))'; then
  echo "setup: Python 3.11 or newer is needed ($PYTHON is $("$PYTHON" --version 2>&1))" >&2
  exit 1
fi
[ -x .venv/bin/python ] || "$PYTHON" -m venv .venv
.venv/bin/python -m pip install -q --upgrade pip
# Exact versions from constraints.txt (bash scripts/lock.sh writes it); a package that
# pyproject.toml names and the file does not is installed at its newest allowed version.
# When the pins no longer fit pyproject.toml (a raised minimum), install without them.
lock=()
[ -f constraints.txt ] && lock=(-c constraints.txt)
install() {
  .venv/bin/python -m pip install -q "${lock[@]}" "$@" && return 0
  [ ${#lock[@]} -gt 0 ] || return 1
  echo "setup: constraints.txt does not fit pyproject.toml; installing without it (run bash scripts/lock.sh)" >&2
  .venv/bin/python -m pip install -q "$@"
}
install -e ".[dev,stats,real,ray]"
# The optional open-vocabulary segmenter (transformers): the CPU build of torch first, so
# pip does not fetch a multi-GB CUDA build; without it those tests skip and say why.
if ! .venv/bin/python -c "import transformers" 2>/dev/null; then
  install "torch==2.13.0" && install -e ".[vision]" \
    || echo "setup: the optional transformers segmenter was not installed; its tests will skip" >&2
fi

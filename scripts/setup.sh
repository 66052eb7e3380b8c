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
.venv/bin/python -m pip install -q -e ".[dev,stats,real,ray]"
# The optional open-vocabulary segmenter (transformers): the CPU build of torch first, so
# pip does not fetch a multi-GB CUDA build; without it those tests skip and say why.
if ! .venv/bin/python -c "import transformers" 2>/dev/null; then
  .venv/bin/python -m pip install -q "torch==2.13.0" && .venv/bin/python -m pip install -q -e ".[vision]" \
    || echo "setup: the optional transformers segmenter was not installed; its tests will skip" >&2
fi

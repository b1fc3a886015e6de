#!/usr/bin/env bash
# Install aquachat into ./.venv and run the main job on the built-in paper world (offline, no API key).
# This is the README's main-job command (`bash scripts/mission.sh`).
set -euo pipefail
cd "$(dirname "$0")/.."
PY="${PYTHON:-python3}"
[ -x .venv/bin/python ] || "$PY" -m venv .venv
.venv/bin/python -m pip install --quiet --upgrade pip
.venv/bin/python -m pip install --quiet -e .
.venv/bin/aquachat plan "${1:-Inspect all fish nets}"

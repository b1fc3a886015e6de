#!/usr/bin/env bash
# Install aquachat into ./.venv and run the main job on the built-in paper world (offline, no API key):
# interpret the instruction, plan with the exact planner, validate, simulate both ROVs, write the run
# folder (figures, report.html) under runs/. This is the README's main-job command.
set -euo pipefail
cd "$(dirname "$0")/.."
PY="${PYTHON:-python3}"
[ -x .venv/bin/python ] || "$PY" -m venv .venv
.venv/bin/python -m pip install --quiet --upgrade pip
.venv/bin/python -m pip install --quiet -e .
.venv/bin/aquachat mission "${1:-Inspect all fish nets}" "${@:2}"
